#include "shadow/sun_from_shadows.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/error.hpp"

namespace umbra::shadow {

SunEstimate estimate_sun(const std::vector<ShadowPair>& pairs) {
  if (pairs.size() < 2) throw Error("sun from shadows: give at least 2 corner/shadow-tip pairs, got " + std::to_string(pairs.size()));
  // Minimise the squared distances of the corners from the lines through their tips along the estimate:
  // sum |d_i × s|² = sum |d_i|² - sᵀ (sum d_i d_iᵀ) s, so s is the top eigenvector of the scatter matrix.
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const Eigen::Vector3d d = pairs[i].corner - pairs[i].tip;
    if (!(d.norm() > 0)) throw Error("sun from shadows: pair " + std::to_string(i) + " has its shadow tip on its corner");
    scatter += d * d.transpose();
    mean += d.normalized();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  Eigen::Vector3d s = eigen.eigenvectors().col(2);
  if (s.dot(mean) < 0) s = -s;  // toward the corners, i.e. toward the sun
  SunEstimate out;
  out.toward_sun = s.normalized();
  double sum = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const Eigen::Vector3d d = (pairs[i].corner - pairs[i].tip).normalized();
    const double cosine = d.dot(out.toward_sun);
    if (cosine <= 0)
      throw Error("sun from shadows: pair " + std::to_string(i) + " points more than 90 degrees from the others: "
                  "check its corner and its tip");
    const double angle = std::atan2(d.cross(out.toward_sun).norm(), cosine) * 180 / M_PI;  // exact near 0, unlike acos
    out.residuals_deg.push_back(angle);
    sum += angle * angle;
  }
  out.rms_deg = std::sqrt(sum / double(pairs.size()));
  out.uncertainty_deg = pairs.size() >= 3 ? out.rms_deg / std::sqrt(double(pairs.size() - 1)) : INFINITY;
  return out;
}

}  // namespace umbra::shadow
