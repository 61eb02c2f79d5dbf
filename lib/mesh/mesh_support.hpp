#pragma once
// Which faces a reconstruction's own 3D points support. Multi-view stereo closes holes and stretches surfaces
// over the sky where no point was ever matched; such faces texture as sky and, worse, cast shadows that do not
// exist. A face is supported when its centre lies within a distance of some point.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <vector>

#include "mesh/mesh.hpp"

namespace umbra::mesh {

// Median distance from each point to its nearest other point (the points' spacing); 0 for fewer than 2.
double median_spacing(const std::vector<Eigen::Vector3d>& points);

// Per face: whether its centre lies within `distance` of one of `points` (a voxel hash, exact within).
std::vector<bool> supported_faces(const TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& points, double distance);

struct SupportReport {
  std::size_t points = 0, faces_before = 0, faces_removed = 0;
  double spacing = 0, distance = 0;
  nlohmann::json to_json() const;
};

// Removes the faces no point supports within factor × median_spacing(points), and the vertices left unused.
// Object and source-face ids stay with their faces. Throws umbra::Error with fewer than 2 points.
SupportReport keep_supported_faces(TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& points, double factor);

}  // namespace umbra::mesh
