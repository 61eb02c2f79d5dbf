#pragma once
// Values that live on the model's surface (sky visibility, bounced light, albedo): a triangular lattice of samples
// on each face, n intervals along two of its edges, (n+1)(n+2)/2 samples, linear between them. Faces get n from
// their longest edge and a spacing, so that a wide ground face resolves what its walls do to it and a small face
// of a reconstruction costs its three corners. One value array per quantity, indexed like the samples.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "mesh/mesh.hpp"

namespace umbra::light {

struct SurfaceGrid {
  std::vector<std::uint16_t> resolution;  // n per face
  std::vector<std::size_t> first;         // per face its first sample, and one past the last at the end
  double spacing = 0;                     // the spacing asked of the longest edges (scene units)

  std::size_t size() const { return first.empty() ? 0 : first.back(); }
  std::size_t faces() const { return resolution.size(); }
  // Sample (i, j) of a face: at v0 + i/n·(v1 - v0) + j/n·(v2 - v0), i + j <= n, rows of j.
  std::size_t index(std::size_t face, int i, int j) const {
    const int n = resolution[face];
    return first[face] + std::size_t(j * (n + 1) - j * (j - 1) / 2 + i);
  }
  Eigen::Vector3d position(const mesh::TriangleMesh& mesh, std::size_t face, int i, int j) const;
  // The same moved `distance` toward the face's centre: rays from a sample on an edge start on its own face, not
  // on the edge a neighbouring face shares (a roof's edge would shadow the wall below it).
  Eigen::Vector3d position_inside(const mesh::TriangleMesh& mesh, std::size_t face, int i, int j, double distance) const;

  // The three samples around the point of barycentric coordinates (b1, b2) (weights of v1 and v2) and their
  // linear weights; coordinates outside the face are clamped onto it.
  struct Weights {
    std::array<std::size_t, 3> sample;
    std::array<float, 3> weight;
  };
  Weights weights(std::size_t face, double b1, double b2) const;
  template <class Values>
  float interpolate(const Values& values, const Weights& w) const {
    return w.weight[0] * values[w.sample[0]] + w.weight[1] * values[w.sample[1]] + w.weight[2] * values[w.sample[2]];
  }
};

// (b1, b2) of the point's projection on the face's plane; NaN for a degenerate face.
Eigen::Vector2d barycentric(const mesh::TriangleMesh& mesh, std::size_t face, const Eigen::Vector3d& point);

// A lattice with samples about `spacing` apart on every face (n = ceil(longest edge / spacing), at most
// max_resolution). spacing <= 0 chooses it so that there are at most about 1.1 x target_samples (or 3 per face
// where the faces alone are more).
SurfaceGrid make_surface_grid(const mesh::TriangleMesh& mesh, double spacing, std::size_t target_samples = 200000,
                              int max_resolution = 256);

}  // namespace umbra::light
