#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "mesh/mesh.hpp"

namespace umbra::mesh {

namespace {
struct DoubleTraits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
};
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;
}  // namespace

void write_ply(const std::string& path, const TriangleMesh& mesh) {
  mesh.validate(path);
  TriMesh tri;
  std::vector<TriMesh::VertexHandle> handles;
  handles.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) handles.push_back(tri.add_vertex({v.x(), v.y(), v.z()}));
  OpenMesh::FPropHandleT<std::int32_t> object_prop, source_prop;
  tri.add_property(object_prop, "object_id");
  tri.add_property(source_prop, "source_face");
  tri.property(object_prop).set_persistent(true);
  tri.property(source_prop).set_persistent(true);
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& t = mesh.faces[f];
    auto fh = tri.add_face(handles[t[0]], handles[t[1]], handles[t[2]]);
    if (!fh.is_valid()) {
      // Non-manifold faces: give them their own copies of the corners, as OpenMesh's importer does.
      fh = tri.add_face(tri.add_vertex(tri.point(handles[t[0]])), tri.add_vertex(tri.point(handles[t[1]])),
                        tri.add_vertex(tri.point(handles[t[2]])));
    }
    if (!fh.is_valid() || std::size_t(fh.idx()) != f) fail(path, "face " + std::to_string(f), "cannot be stored in order");
    tri.property(object_prop, fh) = std::int32_t(mesh.object_ids[f]);
    tri.property(source_prop, fh) = std::int32_t(mesh.source_faces[f]);
  }
  AtomicFile file(path);
  OpenMesh::IO::Options options = OpenMesh::IO::Options::Binary | OpenMesh::IO::Options::Custom;
  if (!OpenMesh::IO::write_mesh(tri, file.temp_path().string() + ".ply", options))
    fail(path, "", "OpenMesh could not write the PLY file");
  std::filesystem::rename(file.temp_path().string() + ".ply", file.temp_path());
  file.commit();
}

}  // namespace umbra::mesh
