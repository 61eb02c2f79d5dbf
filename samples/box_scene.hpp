#pragma once
// What the sample generators share: box buildings on a ground, as triangle meshes written to OBJ with one group
// per object.
#include <Eigen/Core>
#include <array>
#include <string>

#include "core/atomic_file.hpp"
#include "mesh/mesh.hpp"

namespace umbra::samples {

// Two triangles of object `object`, corners counter-clockwise seen from the side the quad faces.
inline void add_quad(mesh::TriangleMesh& m, const std::array<Eigen::Vector3d, 4>& corners, std::uint32_t object) {
  const auto base = std::uint32_t(m.vertices.size());
  for (const auto& c : corners) m.vertices.push_back(c);
  for (const std::array<std::uint32_t, 3> t : {std::array<std::uint32_t, 3>{0, 1, 2}, {0, 2, 3}}) {
    m.faces.push_back({base + t[0], base + t[1], base + t[2]});
    m.object_ids.push_back(object);
    m.source_faces.push_back(std::uint32_t(m.source_faces.size()));
  }
}

// A box standing on z = 0 from `lo` to `hi`: its roof and four walls (no floor), facing out.
inline void add_box(mesh::TriangleMesh& m, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, std::uint32_t object) {
  using Eigen::Vector3d;
  const double x0 = lo.x(), y0 = lo.y(), x1 = hi.x(), y1 = hi.y(), z1 = hi.z();
  add_quad(m, {Vector3d(x0, y0, z1), {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}}, object);  // roof, facing +z
  add_quad(m, {Vector3d(x0, y0, 0), {x1, y0, 0}, {x1, y0, z1}, {x0, y0, z1}}, object);    // -y
  add_quad(m, {Vector3d(x1, y0, 0), {x1, y1, 0}, {x1, y1, z1}, {x1, y0, z1}}, object);    // +x
  add_quad(m, {Vector3d(x1, y1, 0), {x0, y1, 0}, {x0, y1, z1}, {x1, y1, z1}}, object);    // +y
  add_quad(m, {Vector3d(x0, y1, 0), {x0, y0, 0}, {x0, y0, z1}, {x0, y1, z1}}, object);    // -x
}

// OBJ with a group per object ("g NAME" before its faces), whole or not at all.
inline void write_obj(const std::string& path, const mesh::TriangleMesh& m) {
  TextOutput out(path);
  auto& s = out.stream();
  s.precision(17);
  for (const auto& v : m.vertices) s << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  std::uint32_t current = ~0u;
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    if (m.object_ids[f] != current) {
      current = m.object_ids[f];
      s << "g " << m.object_names[current] << '\n';
    }
    s << "f " << m.faces[f][0] + 1 << ' ' << m.faces[f][1] + 1 << ' ' << m.faces[f][2] + 1 << '\n';
  }
  out.commit();
}

}  // namespace umbra::samples
