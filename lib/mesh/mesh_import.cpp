#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/polygon_soup_io.h>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.hpp"
#include "core/input_files.hpp"
#include "mesh/mesh.hpp"
#include "mesh/mesh_file_check.hpp"

namespace umbra::mesh {

namespace {

struct DoubleTraits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
};
using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<DoubleTraits>;

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// Face count the file declares (PLY/OFF header) or holds (OBJ 'f' lines), to tell how many faces the reader
// dropped (OpenMesh refuses faces that repeat a vertex). OBJ also yields each face's group.
struct FileFaces {
  std::size_t count = 0;
  bool known = false;
  bool ply_object_id = false;  // the PLY header declares a face property object_id
  std::vector<std::uint32_t> obj_groups;
  std::vector<std::string> obj_group_names;
};

FileFaces scan_faces(const std::string& path, const std::string& ext) {
  FileFaces out;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (ext == ".ply") {
    while (std::getline(in, line) && line.rfind("end_header", 0) != 0) {
      std::istringstream ss(line);
      std::string a, b;
      std::size_t n = 0;
      if (ss >> a >> b >> n && a == "element" && b == "face") {
        out.count = n;
        out.known = true;
      }
      if (out.known && line.rfind("property", 0) == 0 && line.find(" object_id") != std::string::npos)
        out.ply_object_id = true;
    }
  } else if (ext == ".off") {
    std::size_t nv = 0;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#' || line.rfind("OFF", 0) == 0) continue;
      std::istringstream ss(line);
      if (ss >> nv >> out.count) out.known = true;
      break;
    }
  } else if (ext == ".obj") {
    std::map<std::string, std::uint32_t> ids;
    std::uint32_t current = 0;
    out.obj_group_names.push_back("default");
    while (std::getline(in, line)) {
      if (line.size() < 2) continue;
      if ((line[0] == 'g' || line[0] == 'o') && std::isspace(static_cast<unsigned char>(line[1]))) {
        std::string name = line.substr(2);
        while (!name.empty() && std::isspace(static_cast<unsigned char>(name.back()))) name.pop_back();
        auto [it, inserted] = ids.emplace(name, std::uint32_t(out.obj_group_names.size()));
        if (inserted) out.obj_group_names.push_back(name);
        current = it->second;
      } else if (line[0] == 'f' && std::isspace(static_cast<unsigned char>(line[1]))) {
        out.obj_groups.push_back(current);
      }
    }
    out.count = out.obj_groups.size();
    out.known = true;
  }
  return out;
}

// Reads a PLY face property named object_id of whatever integer type the file used. An id must be at least 0 and
// below 2^32 - 1: the object layer stores id + 1, with 0 for "no model" (a negative id wrapped there).
bool ply_object_ids(PolyMesh& mesh, std::vector<std::uint32_t>& ids, const std::string& path) {
  auto try_type = [&](auto tag) {
    using T = decltype(tag);
    OpenMesh::FPropHandleT<T> prop;
    if (!mesh.get_property_handle(prop, "object_id")) return false;
    for (auto f : mesh.faces()) {
      const auto id = static_cast<long long>(mesh.property(prop, f));
      if (id < 0 || id >= 0xFFFFFFFFll)
        fail(path, "face " + std::to_string(f.idx()), "object_id " + std::to_string(id) + ": expected 0 to 4294967294");
      ids[f.idx()] = static_cast<std::uint32_t>(id);
    }
    return true;
  };
  return try_type(std::int32_t{}) || try_type(std::uint32_t{}) || try_type(std::uint8_t{}) ||
         try_type(std::int16_t{}) || try_type(std::uint16_t{}) || try_type(std::int8_t{});
}

}  // namespace

TriangleMesh read_mesh(const std::string& path, ImportReport* report) {
  open_input(path, "a mesh");  // a named pipe or a device is refused as such, not as missing
  if (!std::filesystem::is_regular_file(path)) fail(path, "", "mesh file not found");
  const std::string ext = lower_extension(path);
  if (ext != ".ply" && ext != ".obj" && ext != ".off" && ext != ".stl")
    fail(path, "", "unsupported mesh format '" + ext + "' (expected .ply, .obj, .off or .stl)");
  // Positions through CGAL's polygon-soup readers, which keep doubles and every face in file order (OpenMesh 9's
  // readers round positions to float, a metre at ECEF magnitudes, and refuse faces that break its connectivity).
  check_mesh_file(path, ext);
  std::vector<CGAL::Epick::Point_3> points;
  std::vector<std::vector<std::size_t>> polygons;
  bool read = false;
  try {
    read = CGAL::IO::read_polygon_soup(path, points, polygons);
  } catch (const std::exception& e) {  // CGAL's OFF scanner resizes by counts it read (std::length_error)
    fail(path, "", std::string("could not read this mesh: ") + e.what());
  }
  if (!read) fail(path, "", "could not read this mesh (malformed or truncated file)");
  if (polygons.empty()) fail(path, "", "the mesh has no faces");

  const FileFaces file = scan_faces(path, ext);
  std::vector<std::uint32_t> polygon_objects(polygons.size(), 0);
  TriangleMesh mesh;
  std::string object_source = "none";
  if (ext == ".ply" && file.ply_object_id) {
    // CGAL's soup reader skips extra face properties; OpenMesh reads them.
    PolyMesh poly;
    OpenMesh::IO::Options options = OpenMesh::IO::Options::Custom;
    std::vector<std::uint32_t> ids;
    if (OpenMesh::IO::read_mesh(poly, path, options) && poly.n_faces() == polygons.size()) {
      ids.assign(poly.n_faces(), 0);
      if (ply_object_ids(poly, ids, path)) {
        polygon_objects = ids;
        object_source = "ply:object_id";
      }
    } else {
      object_source = "none (PLY object_id dropped: OpenMesh refused some faces, so ids cannot be matched)";
    }
  }
  if (ext == ".obj" && file.obj_group_names.size() > 1) {
    if (file.count == polygons.size()) {
      polygon_objects = file.obj_groups;
      mesh.object_names = file.obj_group_names;
      object_source = "obj:groups";
    } else {
      object_source = "none (OBJ groups dropped: " + std::to_string(file.count) + " 'f' lines but " +
                      std::to_string(polygons.size()) + " faces read)";
    }
  }

  mesh.vertices.reserve(points.size());
  for (const auto& p : points) mesh.vertices.emplace_back(p.x(), p.y(), p.z());
  std::size_t triangulated = 0;
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    const auto& ring = polygons[f];
    if (ring.size() < 3) fail(path, "face " + std::to_string(f), "has fewer than 3 vertices");
    for (const auto index : ring)
      if (index >= points.size())
        fail(path, "face " + std::to_string(f), "refers to vertex " + std::to_string(index) + " of " + std::to_string(points.size()));
    if (ring.size() > 3) ++triangulated;
    for (std::size_t k = 1; k + 1 < ring.size(); ++k) {
      mesh.faces.push_back({std::uint32_t(ring[0]), std::uint32_t(ring[k]), std::uint32_t(ring[k + 1])});
      mesh.object_ids.push_back(polygon_objects[f]);
      mesh.source_faces.push_back(std::uint32_t(f));
    }
  }
  mesh.validate(path);
  if (report) {
    report->format = ext.substr(1);
    report->file_vertices = points.size();
    report->file_faces = file.known ? file.count : polygons.size();
    report->polygons_triangulated = triangulated;
    report->triangles = mesh.faces.size();
    report->object_source = object_source;
  }
  return mesh;
}

}  // namespace umbra::mesh
