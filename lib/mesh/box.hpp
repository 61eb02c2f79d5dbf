#pragma once
// An axis-aligned box of 12 outward triangles appended to a mesh: the building block of generated test and
// benchmark scenes.
#include <Eigen/Core>

#include "mesh/mesh.hpp"

namespace umbra::mesh {

inline void add_box(TriangleMesh& m, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const auto base = std::uint32_t(m.vertices.size());
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  const std::uint32_t faces[12][3] = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                                      {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  for (const auto& f : faces) m.faces.push_back({base + f[0], base + f[1], base + f[2]});
}

}  // namespace umbra::mesh
