#pragma once
// The sun measured from the images when the time is unknown (seed section 3.1): each pair joins a 3D corner of
// the model to the point where its shadow tip falls, both in the scene's frame; the direction toward the sun is
// the one closest to all corner-minus-tip directions (least squares on the unit sphere, weighted by length).
#include <Eigen/Core>
#include <vector>

namespace umbra::shadow {

struct ShadowPair {
  Eigen::Vector3d corner;  // the casting corner
  Eigen::Vector3d tip;     // where its shadow falls
};

struct SunEstimate {
  Eigen::Vector3d toward_sun;          // unit
  std::vector<double> residuals_deg;   // angle between each pair's direction and the estimate
  double rms_deg = 0;
  double uncertainty_deg = 0;          // standard error of the direction (rms / sqrt(n - 1)), for n >= 3
};

// Throws umbra::Error with fewer than 2 pairs, a pair whose tip is the corner, or pairs pointing away from
// each other (below the horizon of each other: no common sun).
SunEstimate estimate_sun(const std::vector<ShadowPair>& pairs);

}  // namespace umbra::shadow
