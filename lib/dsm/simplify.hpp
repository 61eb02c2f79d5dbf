#pragma once
// Simplification of a height-field mesh with a stated bound on the vertical error: OpenMesh's decimater
// collapses edges in the order of their quadric error, and a collapse is allowed only while every vertex
// removed so far stays within the bound, measured vertically, of the surface that replaces it. A large grid is
// cut into tiles simplified in parallel, each holding the vertices it shares with another; then the seams are
// simplified over the joined mesh, every vertex the tiles removed carried over, so that the bound holds as for
// one piece.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

namespace umbra::dsm {

struct SimplifyReport {
  std::size_t faces_before = 0, faces_after = 0, vertices_before = 0, vertices_after = 0;
  double max_height_error = 0;  // the bound asked for (m)
  std::size_t tiles = 1;
  std::size_t faces_after_tiles = 0;     // before the seams are simplified
  double tile_seconds = 0, seam_seconds = 0, seconds = 0;
  nlohmann::json to_json() const;
};

// `points`: metres, z up; `fixed`: vertices to keep where they are (walls, the open border). Faces come back
// over the same vertex indices (the collapses keep vertices where they were: no new positions). `face_tiles`:
// the tile of each face (tiles_of_grid), or empty for one piece. Throws umbra::Error when the mesh is not a
// manifold OpenMesh can take.
std::vector<std::array<std::uint32_t, 3>> simplify_heightfield(const std::vector<Eigen::Vector3d>& points,
                                                               const std::vector<std::array<std::uint32_t, 3>>& faces,
                                                               const std::vector<bool>& fixed, double max_height_error,
                                                               SimplifyReport* report = nullptr,
                                                               const std::vector<std::uint32_t>& face_tiles = {});

// Tiles of `tile` x `tile` cells for faces whose cells (j * width + i) are `face_cells`.
std::vector<std::uint32_t> tiles_of_grid(const std::vector<std::uint32_t>& face_cells, int width, int tile);

}  // namespace umbra::dsm
