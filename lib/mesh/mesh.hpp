#pragma once
// The triangle model of a scene: double-precision vertices, triangles with a stable index (the item buffer's ids
// are face index + 1), and per face the object it belongs to and the face of the input file it came from.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace umbra::mesh {

// The farthest a vertex may lie from the origin, as for camera centres (io::kMaxCameraDistance): past the
// geostationary orbit from the Earth's centre. Farther out, the float coordinates the ray caster keeps around its
// local origin would lose the scene (a stray triangle at 1e12 m hid every face).
inline constexpr double kMaxVertexDistance = 1e8;

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<std::uint32_t, 3>> faces;
  std::vector<std::uint32_t> object_ids;    // one per face; 0 when the input has no objects
  std::vector<std::uint32_t> source_faces;  // one per face: index of the polygon in the input file
  std::vector<std::string> object_names;    // OBJ group names, indexed by object id, when known

  std::size_t num_faces() const { return faces.size(); }
  Eigen::Vector3d face_normal(std::size_t f) const;  // unit, counter-clockwise winding
  std::vector<Eigen::Vector3d> face_normals() const;  // every face's, for loops that meet faces many times
  double face_area(std::size_t f) const;
  // Axis-aligned bounds of the vertices.
  std::pair<Eigen::Vector3d, Eigen::Vector3d> bounds() const;
  // Throws umbra::Error when sizes disagree, an index is out of range or a vertex is not finite or farther than
  // kMaxVertexDistance from the origin.
  void validate(const std::string& where) const;
};

// Per face: whether it touches the mesh's open border (a vertex of an edge that only one face has). Where a
// multi-view-stereo or scanned mesh ends is where the reconstruction stopped, not an edge of the scene.
std::vector<bool> faces_at_open_border(const TriangleMesh& mesh);

struct ImportReport {
  std::string format;
  std::size_t file_vertices = 0, file_faces = 0;  // as the reader saw them
  std::size_t polygons_triangulated = 0;          // faces with more than 3 vertices, split into a fan
  std::size_t triangles = 0;
  std::string object_source;  // "ply:object_id", "obj:groups" or "none"
  nlohmann::json to_json() const;
};

struct RepairReport {
  std::size_t input_vertices = 0, input_faces = 0;
  std::size_t degenerate_faces_removed = 0;  // zero area (collinear, CGAL exact predicate) or repeated vertices
  std::size_t duplicate_faces_removed = 0;
  std::size_t duplicate_vertices_merged = 0;
  std::size_t unreferenced_vertices_removed = 0;
  std::size_t output_vertices = 0, output_faces = 0;
  nlohmann::json to_json() const;
};

// Reads PLY (ascii, binary), OBJ, OFF or STL in double precision (CGAL polygon soups; PLY face property
// object_id through OpenMesh); polygons become triangle fans, faces keep file order.
TriangleMesh read_mesh(const std::string& path, ImportReport* report = nullptr);
// Removes degenerate and duplicate faces and unreferenced vertices with CGAL's polygon-mesh-processing, keeping
// the faces in input order and their object and source ids.
RepairReport repair_mesh(TriangleMesh& mesh);
// Binary little-endian PLY with face properties object_id and source_face.
void write_ply(const std::string& path, const TriangleMesh& mesh);

}  // namespace umbra::mesh
