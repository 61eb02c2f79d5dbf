#pragma once
// Nodata holes of a DSM: the 4-connected regions of cells without a height, and their filling by the smoothest
// surface that meets the heights around them (Laplace's equation, solved directly: no iteration to tune).
#include <cstddef>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/image.hpp"

namespace umbra::dsm {

struct Hole {
  std::vector<std::size_t> cells;  // row-major indices j * width + i
  int min_i = 0, min_j = 0, max_i = 0, max_j = 0;  // bounding box, cells
  bool touches_border = false;     // reaches the raster's edge: the fill there extends the nearest data
  bool filled = false;
};

// Every hole of `heights` (NaN = no data), largest first.
std::vector<Hole> find_holes(const Image<float>& heights);

// Fills the holes of at most `max_cells` cells (0: every hole) in place: each filled cell is the mean of its
// four neighbours (the raster's edge reflects). Throws umbra::Error when the sparse solver fails.
void fill_holes(Image<float>& heights, std::vector<Hole>& holes, std::size_t max_cells);

// Counts and sizes for a report: hole count, cells, filled cells, the largest holes with their boxes.
nlohmann::json holes_report(const std::vector<Hole>& holes, double cell_area_m2, std::size_t listed = 10);

}  // namespace umbra::dsm
