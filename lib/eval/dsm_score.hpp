#pragma once
// An estimated DSM scored against the model's (umbra-ortho's) on the same grid, as the DFC2019 and s2p
// evaluations score one: first the estimate is registered by the whole-cell horizontal shift and the vertical
// offset that fit it best (a reconstruction is judged on its shape, not on a georeferencing bias its cameras
// carry), then MAE, RMSE, NMAD and completeness at height thresholds, overall and per object of the model.
#include <nlohmann/json.hpp>
#include <map>
#include <string>
#include <vector>

#include "core/image.hpp"

namespace umbra::eval {

struct DsmScoreOptions {
  int max_shift_cells = 3;     // horizontal search radius; 0: no horizontal registration
  bool vertical_shift = true;  // subtract the median height difference
  std::vector<double> thresholds{0.5, 1, 2};  // completeness: share of the reference within these (m)
};

struct HeightErrors {
  std::size_t cells = 0;      // reference cells with a height
  std::size_t estimated = 0;  // of those, with an estimated height
  double mean_error = 0, mae = 0, rmse = 0, median_error = 0, nmad = 0;  // of estimate - reference (m)
  std::vector<double> completeness;  // per threshold: |error| <= t over all reference cells
  nlohmann::json to_json(const std::vector<double>& thresholds) const;
};

struct DsmScore {
  int shift_x = 0, shift_y = 0;  // the estimate's cell (i + shift_x, j + shift_y) lies over reference cell (i, j)
  double vertical_shift = 0;     // subtracted from the estimate (m)
  std::vector<double> thresholds;
  HeightErrors all;
  HeightErrors unregistered;  // the same at no shift: what the registration took away
  std::map<std::uint32_t, HeightErrors> per_object;  // by object id + 1 (the objects raster's value)
  Image<float> error;  // registered estimate - reference; NaN where either is missing
  nlohmann::json to_json(const std::vector<std::string>& object_names = {}) const;  // names by object id
};

// NaN marks cells without a height. `objects`: empty, or the reference's object id + 1 per cell (0: none).
// Throws umbra::Error when the sizes differ or the two DSMs share no cell at any shift.
DsmScore score_dsm(const Image<float>& reference, const Image<float>& estimate, const Image<std::uint32_t>& objects,
                   const DsmScoreOptions& options);

}  // namespace umbra::eval
