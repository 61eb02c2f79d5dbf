#pragma once
// A height grid as triangles, in grid coordinates (column, row, height; cell (i, j) spans [i, i+1] x [j, j+1],
// rows going south). Each cell is a fan of four triangles around a vertex at its centre, at exactly its height,
// so that the mesh reproduces every sample. A corner takes the mean height of the cells around it that are
// continuous with each other (neighbours within `wall_step`); where neighbours differ by more, each side keeps
// its own corner vertices and a wall joins them, vertical because both lie over the same corner. Cells without
// a height (NaN) get no triangles: the mesh is open there.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "core/image.hpp"

namespace umbra::dsm {

struct GridMesh {
  std::vector<Eigen::Vector3d> points;                // (i, j, height); cell centres at + 0.5
  std::vector<std::array<std::uint32_t, 3>> faces;    // counter-clockwise seen from above on the map
  std::vector<std::uint32_t> face_cells;              // the cell of each face, j * width + i (a wall: its higher cell)
  std::vector<bool> fixed;   // per point: on a wall or on the open border (simplification must keep it)
  std::size_t wall_faces = 0;
  std::size_t walls = 0;     // cell edges with a wall
};

// `wall_step`: the height difference (the grid's height unit) above which two neighbours are separated by a
// wall; 0 gives a block model, infinity a surface without walls.
GridMesh triangulate_grid(const Image<float>& heights, double wall_step);

}  // namespace umbra::dsm
