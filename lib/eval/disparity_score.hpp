#pragma once
// A stereo algorithm's disparity map scored against a pair's truth (synth/pair_truth.hpp), as the Middlebury and
// KITTI benchmarks score one: end-point error and bad-pixel rates, in the pixels both views see and in those the
// other view cannot see (occlusions, where the truth is where the hidden point projects).
#include <nlohmann/json.hpp>
#include <vector>

#include "core/image.hpp"

namespace umbra::eval {

struct RegionScore {
  std::size_t pixels = 0;     // with truth in the region
  std::size_t estimated = 0;  // of those, with a finite estimate
  double mean_error = 0, rms_error = 0, median_error = 0;  // |estimate - truth| over estimated pixels (px)
  std::vector<double> bad;    // per threshold: share of estimated pixels with an error above it
  std::vector<double> bad_or_missing;  // per threshold: share of all pixels, missing estimates counted as bad

  double density() const { return pixels ? double(estimated) / double(pixels) : 0; }
  nlohmann::json to_json(const std::vector<double>& thresholds) const;
};

struct DisparityScore {
  std::vector<double> thresholds;
  RegionScore visible, occluded, all;
  Image<float> error;  // |estimate - truth| where both exist, NaN elsewhere
  nlohmann::json to_json() const;
};

// `truth`: disparity (finite where the point projects into the other view); `visibility`: PairVisibility codes
// (1 visible, 2 hidden). Throws umbra::Error when the sizes differ.
DisparityScore score_disparity(const Image<float>& estimate, const Image<float>& truth,
                               const Image<std::uint8_t>& visibility, const std::vector<double>& thresholds = {1, 2, 3});

}  // namespace umbra::eval
