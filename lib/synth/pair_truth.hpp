#pragma once
// Correspondence truth for a pair (what stereo and optical-flow algorithms are scored with): for every pixel of
// view A that sees the model, where the same scene point falls in view B, whether B sees it there or something
// nearer hides it, and the column (or row) difference: the disparity of a pair rectified along rows (or columns,
// as an along-track pushbroom pair is).
#include <cstdint>

#include "core/image.hpp"
#include "raycast/scene.hpp"
#include "sensor/sensor.hpp"

namespace umbra::synth {

enum PairVisibility : std::uint8_t { kPairNoModel = 0, kPairVisible = 1, kPairHidden = 2, kPairOutside = 3 };

struct PairTruth {
  Image<double> position_in_b;  // column, row in B (NaN unless visible)
  // Column (row) in A - column (row) in B: where visible, and where hidden too (where the point projects in B,
  // behind what hides it: the truth of a stereo algorithm's guess in occlusions). NaN outside B or off the model.
  Image<float> disparity;
  Image<std::uint8_t> visibility;  // PairVisibility
  std::size_t visible = 0, hidden = 0, outside = 0;
};

// `range_a`: A's depth layer (range along the pixel-centre ray). A point is visible in B when B's ray through its
// projection first meets the model within `relative_tolerance` of the point's range.
enum class DisparityAxis { Columns, Rows };

PairTruth pair_truth(const raycast::Scene& scene, const sensor::Sensor& a, const sensor::Sensor& b,
                     const Image<float>& range_a, DisparityAxis axis = DisparityAxis::Columns,
                     double relative_tolerance = 1e-4);

}  // namespace umbra::synth
