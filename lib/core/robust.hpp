#pragma once
// The robust scale and weights every re-weighted fit in umbra uses, so that one choice holds everywhere: the
// scale is the normalised median absolute residual, the weights Cauchy's at 2.385 sigmas (95% efficiency
// under Gaussian noise).
#include <cmath>
#include <vector>

#include "core/statistics.hpp"

namespace umbra {

// Cauchy weight scale, in robust sigmas.
constexpr double kCauchyScale = 2.385;

// sigma of Gaussian noise from residuals of either sign (the median absolute deviation about zero, normalised).
inline double robust_sigma(std::vector<double> residuals) {
  for (double& r : residuals) r = std::abs(r);
  return 1.4826 * median(std::move(residuals));
}

// Weight of a residual r at robust scale sigma.
inline double cauchy_weight(double r, double sigma) { return 1 / (1 + std::pow(r / (kCauchyScale * sigma), 2)); }

}  // namespace umbra
