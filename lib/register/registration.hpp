#pragma once
// The paper's check of model and camera (section 2.1): how well the model's boundaries, seen through the
// camera, agree with the photo's edges, at the camera's pose and at small pixel shifts of the model.
#include <vector>

#include "core/image.hpp"

namespace umbra::registration {

struct RegistrationResult {
  double score_at_zero = 0;        // correlation at the camera's pose
  double best_dx = 0, best_dy = 0; // model shift (pixels, sub-pixel by parabola) that correlates best
  double best_score = 0;
  int search_radius = 0;
};

// Normalised cross-correlation between photo_edges(x + dx, y + dy) and model_edges(x, y) for |dx|, |dy| <= radius,
// over the pixels where `mask` is non-zero (the model's footprint, grown by the radius); the best shift is where
// the model's edges would have to move to meet the photo's.
RegistrationResult register_edges(const Image<float>& photo_edges, const Image<float>& model_edges,
                                  const Image<float>& mask, int radius);

// The photo (grey or colour, 8 bit) with the model's boundaries drawn over it.
Image<std::uint8_t> overlay(const Image<std::uint8_t>& photo, const Image<float>& boundaries);

}  // namespace umbra::registration
