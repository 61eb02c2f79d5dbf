#include "eval/disparity_score.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/statistics.hpp"
#include "eval/report_values.hpp"

namespace umbra::eval {

namespace {

// The errors of one region; missing estimates counted apart.
struct RegionErrors {
  std::vector<double> errors;
  std::size_t missing = 0;
};

RegionScore summarise(const RegionErrors& r, const std::vector<double>& thresholds) {
  RegionScore s;
  s.estimated = r.errors.size();
  s.pixels = s.estimated + r.missing;
  s.bad.assign(thresholds.size(), 0);
  s.bad_or_missing.assign(thresholds.size(), s.pixels ? double(r.missing) / double(s.pixels) : 0);
  if (r.errors.empty()) {
    s.mean_error = s.rms_error = s.median_error = NAN;
    return s;
  }
  double sum = 0, squares = 0;
  for (double e : r.errors) {
    sum += e;
    squares += e * e;
    for (std::size_t t = 0; t < thresholds.size(); ++t)
      if (e > thresholds[t]) s.bad[t] += 1;
  }
  const double n = double(r.errors.size());
  s.mean_error = sum / n;
  s.rms_error = std::sqrt(squares / n);
  s.median_error = median(r.errors);
  for (std::size_t t = 0; t < thresholds.size(); ++t) {
    s.bad_or_missing[t] += s.bad[t] / double(s.pixels);
    s.bad[t] /= n;
  }
  return s;
}

}  // namespace

nlohmann::json RegionScore::to_json(const std::vector<double>& thresholds) const {
  nlohmann::json bad_rates, bad_missing;
  for (std::size_t t = 0; t < thresholds.size(); ++t) {
    bad_rates[threshold_key(thresholds[t])] = bad[t];
    bad_missing[threshold_key(thresholds[t])] = bad_or_missing[t];
  }
  return {{"pixels", pixels}, {"estimated", estimated}, {"density", density()}, {"mean_error_px", nullable(mean_error)},
          {"rms_error_px", nullable(rms_error)}, {"median_error_px", nullable(median_error)}, {"bad", bad_rates},
          {"bad_or_missing", bad_missing}};
}

nlohmann::json DisparityScore::to_json() const {
  return {{"visible", visible.to_json(thresholds)}, {"occluded", occluded.to_json(thresholds)},
          {"all", all.to_json(thresholds)}};
}

DisparityScore score_disparity(const Image<float>& estimate, const Image<float>& truth,
                               const Image<std::uint8_t>& visibility, const std::vector<double>& thresholds) {
  if (estimate.width != truth.width || estimate.height != truth.height || visibility.width != truth.width ||
      visibility.height != truth.height)
    throw Error("disparity score: the estimate is " + std::to_string(estimate.width) + " x " +
                std::to_string(estimate.height) + ", the truth " + std::to_string(truth.width) + " x " +
                std::to_string(truth.height) + " (visibility " + std::to_string(visibility.width) + " x " +
                std::to_string(visibility.height) + ")");
  if (estimate.channels != 1 || truth.channels != 1 || visibility.channels != 1)
    throw Error("disparity score: the estimate, truth and visibility must have one channel each");
  constexpr std::uint8_t kVisible = 1, kHidden = 2;
  DisparityScore score;
  score.thresholds = thresholds;
  score.error = Image<float>(truth.width, truth.height, 1, NAN);
  RegionErrors visible, occluded;
  for (std::size_t i = 0; i < truth.pixels.size(); ++i) {
    const std::uint8_t v = visibility.pixels[i];
    if ((v != kVisible && v != kHidden) || !std::isfinite(truth.pixels[i])) continue;
    RegionErrors& region = v == kVisible ? visible : occluded;
    if (!std::isfinite(estimate.pixels[i])) {
      ++region.missing;
      continue;
    }
    const float e = std::abs(estimate.pixels[i] - truth.pixels[i]);
    score.error.pixels[i] = e;
    region.errors.push_back(e);
  }
  RegionErrors all{visible.errors, visible.missing + occluded.missing};
  all.errors.insert(all.errors.end(), occluded.errors.begin(), occluded.errors.end());
  score.visible = summarise(visible, thresholds);
  score.occluded = summarise(occluded, thresholds);
  score.all = summarise(all, thresholds);
  return score;
}

}  // namespace umbra::eval
