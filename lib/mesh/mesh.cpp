#include "mesh/mesh.hpp"

#include <map>

#include <Eigen/Geometry>

#include "core/error.hpp"

namespace umbra::mesh {

Eigen::Vector3d TriangleMesh::face_normal(std::size_t f) const {
  const auto& t = faces[f];
  return (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).normalized();
}

std::vector<Eigen::Vector3d> TriangleMesh::face_normals() const {
  std::vector<Eigen::Vector3d> normals(faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f) normals[f] = face_normal(f);
  return normals;
}

double TriangleMesh::face_area(std::size_t f) const {
  const auto& t = faces[f];
  return 0.5 * (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).norm();
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> TriangleMesh::bounds() const {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const auto& v : vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return {lo, hi};
}

void TriangleMesh::validate(const std::string& where) const {
  if (object_ids.size() != faces.size() || source_faces.size() != faces.size())
    fail(where, "", "per-face ids do not match the face count");
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (!vertices[i].allFinite()) fail(where, "vertex " + std::to_string(i), "coordinates are not finite");
    if (!(vertices[i].norm() <= kMaxVertexDistance))
      fail(where, "vertex " + std::to_string(i),
           "lies " + shown(vertices[i].norm()) + " m from the origin; expected at most " + shown(kMaxVertexDistance) +
               " m (a stray vertex, or coordinates in the wrong unit)");
  }
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (auto v : faces[f])
      if (v >= vertices.size())
        fail(where, "face " + std::to_string(f), "vertex index " + std::to_string(v) + " out of range (" +
                                                     std::to_string(vertices.size()) + " vertices)");
}

nlohmann::json ImportReport::to_json() const {
  return {{"format", format}, {"file_vertices", file_vertices}, {"file_faces", file_faces},
          {"polygons_triangulated", polygons_triangulated}, {"triangles", triangles}, {"objects", object_source}};
}

nlohmann::json RepairReport::to_json() const {
  return {{"input_vertices", input_vertices},
          {"input_faces", input_faces},
          {"degenerate_faces_removed", degenerate_faces_removed},
          {"duplicate_faces_removed", duplicate_faces_removed},
          {"duplicate_vertices_merged", duplicate_vertices_merged},
          {"unreferenced_vertices_removed", unreferenced_vertices_removed},
          {"output_vertices", output_vertices},
          {"output_faces", output_faces}};
}

std::vector<bool> faces_at_open_border(const TriangleMesh& mesh) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edge_uses;
  for (const auto& f : mesh.faces)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = f[std::size_t(k)], b = f[std::size_t((k + 1) % 3)];
      ++edge_uses[{std::min(a, b), std::max(a, b)}];
    }
  std::vector<bool> border_vertex(mesh.vertices.size(), false);
  for (const auto& [edge, uses] : edge_uses)
    if (uses == 1) border_vertex[edge.first] = border_vertex[edge.second] = true;
  std::vector<bool> out(mesh.faces.size(), false);
  for (std::size_t i = 0; i < mesh.faces.size(); ++i)
    for (auto v : mesh.faces[i]) out[i] = out[i] || border_vertex[v];
  return out;
}

}  // namespace umbra::mesh
