#include "mesh/mesh_support.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "core/error.hpp"

namespace umbra::mesh {

namespace {

// Points in cubic cells of a given size; a query looks in its own cell and the 26 around it.
class VoxelHash {
 public:
  VoxelHash(const std::vector<Eigen::Vector3d>& points, double cell) : points_(points), cell_(cell) {
    for (std::size_t i = 0; i < points.size(); ++i) cells_[key(cell_of(points[i]))].push_back(i);
  }
  // The distance to the nearest point within one cell size (infinity beyond), leaving out `self`.
  double nearest(const Eigen::Vector3d& x, std::size_t self = std::numeric_limits<std::size_t>::max()) const {
    const Eigen::Vector3i c = cell_of(x);
    double best = std::numeric_limits<double>::infinity();
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (const std::size_t i : it->second)
            if (i != self) best = std::min(best, (points_[i] - x).norm());
        }
    return best <= cell_ ? best : std::numeric_limits<double>::infinity();
  }

 private:
  Eigen::Vector3i cell_of(const Eigen::Vector3d& x) const {
    return {int(std::floor(x.x() / cell_)), int(std::floor(x.y() / cell_)), int(std::floor(x.z() / cell_))};
  }
  static std::int64_t key(const Eigen::Vector3i& c) {
    return (std::int64_t(c.x()) * 73856093) ^ (std::int64_t(c.y()) * 19349663) ^ (std::int64_t(c.z()) * 83492791);
  }
  const std::vector<Eigen::Vector3d>& points_;
  double cell_;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells_;
};

}  // namespace

double median_spacing(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 2) return 0;
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const auto& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  // A first cell from the bounding box's diagonal (large enough for flat sets too), doubled until most points
  // find a neighbour within one cell; then the median is one of the exact distances found.
  double cell = std::max((hi - lo).norm(), 1e-12) / std::cbrt(double(points.size()));
  for (int attempt = 0; attempt < 30; ++attempt, cell *= 2) {
    const VoxelHash hash(points, cell);
    std::vector<double> d(points.size());
    tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t i) { d[i] = hash.nearest(points[i], i); });
    const std::size_t found = std::count_if(d.begin(), d.end(), [](double v) { return std::isfinite(v); });
    if (found * 4 < points.size() * 3) continue;
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    if (std::isfinite(d[d.size() / 2])) return d[d.size() / 2];
  }
  throw Error("point spacing: the points are too spread to find neighbours");
}

std::vector<bool> supported_faces(const TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& points, double distance) {
  const VoxelHash hash(points, distance);
  std::vector<bool> out(mesh.num_faces());
  std::vector<char> flags(mesh.num_faces(), 0);
  tbb::parallel_for(std::size_t(0), mesh.num_faces(), [&](std::size_t f) {
    const auto& t = mesh.faces[f];
    const Eigen::Vector3d centre = (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3;
    flags[f] = std::isfinite(hash.nearest(centre));
  });
  for (std::size_t f = 0; f < flags.size(); ++f) out[f] = flags[f];
  return out;
}

nlohmann::json SupportReport::to_json() const {
  return {{"points", points}, {"point_spacing", spacing}, {"support_distance", distance},
          {"faces_before", faces_before}, {"faces_removed", faces_removed}};
}

SupportReport keep_supported_faces(TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& points, double factor) {
  if (points.size() < 2) throw Error("mesh support: needs 2 or more points, got " + std::to_string(points.size()));
  SupportReport report;
  report.points = points.size();
  report.faces_before = mesh.num_faces();
  report.spacing = median_spacing(points);
  report.distance = factor * report.spacing;
  const auto keep = supported_faces(mesh, points, report.distance);
  TriangleMesh out;
  out.object_names = mesh.object_names;
  std::vector<std::uint32_t> new_index(mesh.vertices.size(), std::numeric_limits<std::uint32_t>::max());
  for (std::size_t f = 0; f < mesh.num_faces(); ++f) {
    if (!keep[f]) {
      ++report.faces_removed;
      continue;
    }
    std::array<std::uint32_t, 3> face;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = mesh.faces[f][k];
      if (new_index[v] == std::numeric_limits<std::uint32_t>::max()) {
        new_index[v] = std::uint32_t(out.vertices.size());
        out.vertices.push_back(mesh.vertices[v]);
      }
      face[k] = new_index[v];
    }
    out.faces.push_back(face);
    out.object_ids.push_back(mesh.object_ids[f]);
    out.source_faces.push_back(mesh.source_faces[f]);
  }
  mesh = std::move(out);
  return report;
}

}  // namespace umbra::mesh
