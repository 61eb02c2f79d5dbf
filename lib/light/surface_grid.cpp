#include "light/surface_grid.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace umbra::light {

Eigen::Vector3d SurfaceGrid::position(const mesh::TriangleMesh& mesh, std::size_t face, int i, int j) const {
  const auto& f = mesh.faces[face];
  const Eigen::Vector3d& v0 = mesh.vertices[f[0]];
  const double n = resolution[face];
  return v0 + (i / n) * (mesh.vertices[f[1]] - v0) + (j / n) * (mesh.vertices[f[2]] - v0);
}

Eigen::Vector3d SurfaceGrid::position_inside(const mesh::TriangleMesh& mesh, std::size_t face, int i, int j,
                                             double distance) const {
  const Eigen::Vector3d p = position(mesh, face, i, j);
  const auto& f = mesh.faces[face];
  const Eigen::Vector3d centre = (mesh.vertices[f[0]] + mesh.vertices[f[1]] + mesh.vertices[f[2]]) / 3;
  const double to_centre = (centre - p).norm();
  return to_centre > distance ? Eigen::Vector3d(p + distance / to_centre * (centre - p)) : centre;
}

SurfaceGrid::Weights SurfaceGrid::weights(std::size_t face, double b1, double b2) const {
  if (!std::isfinite(b1) || !std::isfinite(b2)) b1 = b2 = 1.0 / 3;
  b1 = std::clamp(b1, 0.0, 1.0);
  b2 = std::clamp(b2, 0.0, 1.0);
  if (b1 + b2 > 1) {
    const double s = b1 + b2;
    b1 /= s;
    b2 /= s;
  }
  const int n = resolution[face];
  const double u = b1 * n, v = b2 * n;
  int i = std::min(int(u), n - 1), j = std::min(int(v), n - 1);
  if (i + j > n - 1) {  // on the far edge: the last lower cell of its row
    if (i > 0) i = n - 1 - j; else j = n - 1 - i;
  }
  const double fu = u - i, fv = v - j;
  Weights w;
  if (fu + fv <= 1 || i + j + 2 > n) {
    w.sample = {index(face, i, j), index(face, i + 1, j), index(face, i, j + 1)};
    w.weight = {float(1 - fu - fv), float(fu), float(fv)};
  } else {  // the upper cell of the square (i, j): corners (i+1, j+1), (i, j+1), (i+1, j)
    w.sample = {index(face, i + 1, j + 1), index(face, i, j + 1), index(face, i + 1, j)};
    w.weight = {float(fu + fv - 1), float(1 - fu), float(1 - fv)};
  }
  for (auto& x : w.weight) x = std::max(x, 0.0f);
  const float total = w.weight[0] + w.weight[1] + w.weight[2];
  for (auto& x : w.weight) x /= total;
  return w;
}

Eigen::Vector2d barycentric(const mesh::TriangleMesh& mesh, std::size_t face, const Eigen::Vector3d& point) {
  const auto& f = mesh.faces[face];
  const Eigen::Vector3d& v0 = mesh.vertices[f[0]];
  const Eigen::Vector3d e1 = mesh.vertices[f[1]] - v0, e2 = mesh.vertices[f[2]] - v0, d = point - v0;
  const double a = e1.dot(e1), b = e1.dot(e2), c = e2.dot(e2), p = d.dot(e1), q = d.dot(e2);
  const double det = a * c - b * b;
  if (!(std::abs(det) > 1e-30 * a * c)) return {NAN, NAN};
  return {(c * p - b * q) / det, (a * q - b * p) / det};
}

namespace {

// Intervals per edge of face f at `spacing`: from its longest edge, so a long thin face gets as many as a wide one.
int face_resolution(const mesh::TriangleMesh& mesh, std::size_t f, double spacing, int max_resolution) {
  const auto& t = mesh.faces[f];
  double longest = 0;
  for (int k = 0; k < 3; ++k) longest = std::max(longest, (mesh.vertices[t[k]] - mesh.vertices[t[(k + 1) % 3]]).norm());
  const double wanted = std::ceil(longest / spacing);
  return std::isfinite(wanted) ? int(std::clamp(wanted, 1.0, double(max_resolution))) : 1;
}

std::size_t lattice_samples(int n) { return std::size_t(n + 1) * std::size_t(n + 2) / 2; }

std::size_t samples_at(const mesh::TriangleMesh& mesh, double spacing, int max_resolution) {
  std::size_t total = 0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) total += lattice_samples(face_resolution(mesh, f, spacing, max_resolution));
  return total;
}

// The spacing that gives about `target` samples. The area's estimate is a start: the lattice follows each face's
// longest edge, so slivers (gable roofs, long ground strips) hold more samples than their area (a 200 m block had
// 3x the target). The count falls as the spacing grows; at most 12 corrections by the square root of the ratio,
// and a face never has fewer than its 3 corners.
double spacing_for(const mesh::TriangleMesh& mesh, std::size_t target, int max_resolution) {
  double area = 0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) area += mesh.face_area(f);
  // A lattice of spacing h holds about 2/√3 samples per h² of area (h²·√3/4 per half cell, one sample per two).
  double spacing = std::sqrt(area * 2 / std::sqrt(3.0) / double(target));
  if (!(spacing > 0)) return 1;
  const std::size_t floor_samples = 3 * mesh.faces.size();
  for (int round = 0; round < 12; ++round) {
    const std::size_t count = samples_at(mesh, spacing, max_resolution);
    if (count <= target + target / 10 || count <= floor_samples + floor_samples / 10) break;
    spacing *= std::sqrt(double(count) / double(target));
  }
  return spacing;
}

}  // namespace

SurfaceGrid make_surface_grid(const mesh::TriangleMesh& mesh, double spacing, std::size_t target_samples,
                              int max_resolution) {
  if (max_resolution < 1 || max_resolution > 65535) throw Error("surface grid: max_resolution must be in [1, 65535]");
  if (!(spacing > 0)) spacing = spacing_for(mesh, std::max<std::size_t>(target_samples, 1), max_resolution);
  SurfaceGrid grid;
  grid.spacing = spacing;
  grid.resolution.resize(mesh.faces.size());
  grid.first.resize(mesh.faces.size() + 1);
  std::size_t total = 0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const int n = face_resolution(mesh, f, spacing, max_resolution);
    grid.resolution[f] = std::uint16_t(n);
    grid.first[f] = total;
    total += lattice_samples(n);
  }
  grid.first.back() = total;
  return grid;
}

}  // namespace umbra::light
