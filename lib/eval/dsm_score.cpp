#include "eval/dsm_score.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "core/statistics.hpp"
#include "eval/report_values.hpp"

namespace umbra::eval {

namespace {

// Estimate minus reference at one shift, over the cells where both have a height.
std::vector<double> differences(const Image<float>& reference, const Image<float>& estimate, int dx, int dy) {
  std::vector<double> d;
  d.reserve(reference.pixels.size());
  for (int j = 0; j < reference.height; ++j) {
    const int je = j + dy;
    if (je < 0 || je >= estimate.height) continue;
    for (int i = 0; i < reference.width; ++i) {
      const int ie = i + dx;
      if (ie < 0 || ie >= estimate.width) continue;
      const float r = reference.at(i, j), e = estimate.at(ie, je);
      if (std::isfinite(r) && std::isfinite(e)) d.push_back(double(e) - double(r));
    }
  }
  return d;
}

// The shift's score: the mean absolute difference about the median (a vertical offset costs nothing).
double misfit(const std::vector<double>& d, bool vertical_shift, double* offset) {
  *offset = vertical_shift ? median(d) : 0;
  double sum = 0;
  for (double v : d) sum += std::abs(v - *offset);
  return sum / double(d.size());
}

HeightErrors summarise(const std::vector<double>& errors, std::size_t cells, const std::vector<double>& thresholds) {
  HeightErrors h;
  h.cells = cells;
  h.estimated = errors.size();
  h.completeness.assign(thresholds.size(), 0);
  if (errors.empty()) {
    h.mean_error = h.mae = h.rmse = h.median_error = h.nmad = NAN;
    return h;
  }
  double sum = 0, abs_sum = 0, squares = 0;
  for (double e : errors) {
    sum += e;
    abs_sum += std::abs(e);
    squares += e * e;
    for (std::size_t t = 0; t < thresholds.size(); ++t)
      if (std::abs(e) <= thresholds[t]) h.completeness[t] += 1;
  }
  const double n = double(errors.size());
  h.mean_error = sum / n;
  h.mae = abs_sum / n;
  h.rmse = std::sqrt(squares / n);
  h.median_error = median(errors);
  std::vector<double> deviations(errors);
  for (double& v : deviations) v = std::abs(v - h.median_error);
  h.nmad = 1.4826 * median(std::move(deviations));
  for (double& c : h.completeness) c /= double(cells);
  return h;
}

}  // namespace

nlohmann::json HeightErrors::to_json(const std::vector<double>& thresholds) const {
  nlohmann::json c;
  for (std::size_t t = 0; t < thresholds.size(); ++t) c[threshold_key(thresholds[t], "m")] = completeness[t];
  return {{"cells", cells}, {"estimated", estimated}, {"mean_error_m", nullable(mean_error)}, {"mae_m", nullable(mae)},
          {"rmse_m", nullable(rmse)}, {"median_error_m", nullable(median_error)}, {"nmad_m", nullable(nmad)},
          {"completeness", c}};
}

nlohmann::json DsmScore::to_json(const std::vector<std::string>& object_names) const {
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& [id, errors] : per_object) {
    nlohmann::json o = errors.to_json(thresholds);
    o["object"] = id - 1;
    if (id - 1 < object_names.size() && !object_names[id - 1].empty()) o["name"] = object_names[id - 1];
    objects.push_back(o);
  }
  return {{"registration", {{"shift_cells", {shift_x, shift_y}}, {"vertical_shift_m", vertical_shift}}},
          {"all", all.to_json(thresholds)}, {"unregistered", unregistered.to_json(thresholds)}, {"objects", objects}};
}

DsmScore score_dsm(const Image<float>& reference, const Image<float>& estimate, const Image<std::uint32_t>& objects,
                   const DsmScoreOptions& options) {
  if (reference.width != estimate.width || reference.height != estimate.height)
    throw Error("DSM score: the estimate is " + std::to_string(estimate.width) + " x " + std::to_string(estimate.height) +
                " cells, the reference " + std::to_string(reference.width) + " x " + std::to_string(reference.height) +
                " (write the estimate on the reference's grid)");
  if (!objects.pixels.empty() && (objects.width != reference.width || objects.height != reference.height))
    throw Error("DSM score: the objects raster's size differs from the reference's");
  DsmScore score;
  score.thresholds = options.thresholds;
  double best = std::numeric_limits<double>::infinity();
  const int r = std::max(0, options.max_shift_cells);
  const std::size_t least_overlap = std::max<std::size_t>(1, reference.pixels.size() / 100);
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      const auto d = differences(reference, estimate, dx, dy);
      if (d.size() < least_overlap) continue;  // a shift that keeps a sliver would win by luck
      double offset = 0;
      const double m = misfit(d, options.vertical_shift, &offset);
      if (m < best) best = m, score.shift_x = dx, score.shift_y = dy, score.vertical_shift = offset;
    }
  if (!std::isfinite(best)) throw Error("DSM score: the estimate and the reference have no cell in common");

  score.error = Image<float>(reference.width, reference.height, 1, NAN);
  std::vector<double> all;
  std::size_t cells = 0;
  std::map<std::uint32_t, std::pair<std::vector<double>, std::size_t>> by_object;
  for (int j = 0; j < reference.height; ++j)
    for (int i = 0; i < reference.width; ++i) {
      const float ref = reference.at(i, j);
      if (!std::isfinite(ref)) continue;
      ++cells;
      const std::uint32_t object = objects.pixels.empty() ? 0 : objects.at(i, j);
      auto* of_object = objects.pixels.empty() || object == 0 ? nullptr : &by_object[object];
      if (of_object) ++of_object->second;
      const int ie = i + score.shift_x, je = j + score.shift_y;
      if (ie < 0 || je < 0 || ie >= estimate.width || je >= estimate.height) continue;
      const float est = estimate.at(ie, je);
      if (!std::isfinite(est)) continue;
      const double e = double(est) - score.vertical_shift - double(ref);
      score.error.at(i, j) = float(e);
      all.push_back(e);
      if (of_object) of_object->first.push_back(e);
    }
  score.all = summarise(all, cells, options.thresholds);
  score.unregistered = summarise(differences(reference, estimate, 0, 0), cells, options.thresholds);
  for (const auto& [id, errors] : by_object) score.per_object[id] = summarise(errors.first, errors.second, options.thresholds);
  return score;
}

}  // namespace umbra::eval
