#include "camera/distortion.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace umbra::camera {

namespace {

struct RadialTerms {
  double factor;      // N/D
  double derivative;  // d(N/D)/ds
};

RadialTerms radial_terms(const Distortion& dist, double s) {
  const auto& a = dist.radial_num;
  const auto& b = dist.radial_den;
  const double n = 1 + s * (a[0] + s * (a[1] + s * (a[2] + s * a[3])));
  const double dn = a[0] + s * (2 * a[1] + s * (3 * a[2] + s * 4 * a[3]));
  const double d = 1 + s * (b[0] + s * (b[1] + s * b[2]));
  const double dd = b[0] + s * (2 * b[1] + s * 3 * b[2]);
  return {n / d, (dn * d - n * dd) / (d * d)};
}

double denominator(const Distortion& dist, double s) {
  const auto& b = dist.radial_den;
  return 1 + s * (b[0] + s * (b[1] + s * b[2]));
}

}  // namespace

bool Distortion::is_identity() const {
  for (double c : radial_num)
    if (c != 0) return false;
  for (double c : radial_den)
    if (c != 0) return false;
  return is_radial_only();
}

double Distortion::radial_factor(double s) const { return radial_terms(*this, s).factor; }

double Distortion::distorted_radius(double r, double* derivative) const {
  const RadialTerms t = radial_terms(*this, r * r);
  if (derivative) *derivative = t.factor + 2 * r * r * t.derivative;
  return r * t.factor;
}

Eigen::Vector2d Distortion::apply(const Eigen::Vector2d& m) const {
  const double u = m.x(), v = m.y();
  const double s = u * u + v * v;
  const double r = radial_factor(s);
  return {u * r + 2 * p1 * u * v + p2 * (s + 2 * u * u) + sx1 * s,
          v * r + 2 * p2 * u * v + p1 * (s + 2 * v * v) + sy1 * s};
}

Eigen::Vector2d Distortion::apply(const Eigen::Vector2d& m, Eigen::Matrix2d& jacobian) const {
  const double u = m.x(), v = m.y();
  const double s = u * u + v * v;
  const RadialTerms t = radial_terms(*this, s);
  jacobian(0, 0) = t.factor + 2 * t.derivative * u * u + 2 * p1 * v + 6 * p2 * u + 2 * sx1 * u;
  jacobian(0, 1) = 2 * t.derivative * u * v + 2 * p1 * u + 2 * p2 * v + 2 * sx1 * v;
  jacobian(1, 0) = 2 * t.derivative * u * v + 2 * p2 * v + 2 * p1 * u + 2 * sy1 * u;
  jacobian(1, 1) = t.factor + 2 * t.derivative * v * v + 2 * p2 * u + 6 * p1 * v + 2 * sy1 * v;
  return {u * t.factor + 2 * p1 * u * v + p2 * (s + 2 * u * u) + sx1 * s,
          v * t.factor + 2 * p2 * u * v + p1 * (s + 2 * v * v) + sy1 * s};
}

double fold_radius(const Distortion& dist, double r_limit) {
  if (dist.radial_num == std::array<double, 4>{0, 0, 0, 0} && dist.radial_den == std::array<double, 3>{0, 0, 0})
    return r_limit;
  // The radial map folds where dρ/dr stops being positive or where D(s) reaches zero (a pole).
  auto unfolded = [&](double r) {
    double slope = 0;
    dist.distorted_radius(r, &slope);
    return slope > 0 && denominator(dist, r * r) > 0 && std::isfinite(slope);
  };
  constexpr int kSteps = 4096;
  double previous = 0;
  for (int i = 1; i <= kSteps; ++i) {
    const double r = r_limit * i / kSteps;
    if (!unfolded(r)) {
      double lo = previous, hi = r;
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (lo + hi);
        (unfolded(mid) ? lo : hi) = mid;
      }
      return lo;
    }
    previous = r;
  }
  return r_limit;
}

namespace {

// Radius r in [0, r_fold] with ρ(r) = target, by Newton safeguarded with bisection (ρ increases on that range).
std::optional<double> solve_radius(const Distortion& dist, double target, double r_fold,
                                   const UndistortSettings& settings, int& iterations) {
  if (target == 0) return 0.0;
  double lo = 0, hi = r_fold;
  if (dist.distorted_radius(hi) < target) return std::nullopt;  // beyond the fold or the model's range
  double r = std::min(target, 0.5 * (lo + hi));
  if (r <= lo || r >= hi) r = 0.5 * (lo + hi);
  for (iterations = 1; iterations <= 4 * settings.max_iterations; ++iterations) {
    double slope = 0;
    const double f = dist.distorted_radius(r, &slope) - target;
    if (std::abs(f) < settings.tolerance) return r;
    (f < 0 ? lo : hi) = r;
    double next = r - f / slope;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (hi - lo < 1e-17) return r;
    r = next;
  }
  return std::nullopt;
}

bool positive_along_segment(const Distortion& dist, const Eigen::Vector2d& m) {
  constexpr int kSamples = 16;
  Eigen::Matrix2d jacobian;
  for (int i = 1; i <= kSamples; ++i) {
    dist.apply(m * (double(i) / kSamples), jacobian);
    if (!(jacobian.determinant() > 0)) return false;
  }
  return true;
}

}  // namespace

double jacobian_positive_radius(const Distortion& dist, double r_fold, double r_limit) {
  constexpr int kRings = 256, kRays = 256;
  const double outer = std::min(r_fold, r_limit);
  if (!(outer > 0) || !std::isfinite(outer)) return 0;
  Eigen::Matrix2d jacobian;
  for (int ring = 1; ring <= kRings; ++ring) {
    const double r = outer * ring / kRings;
    for (int ray = 0; ray < kRays; ++ray) {
      const double angle = 2 * M_PI * ray / kRays;
      dist.apply(Eigen::Vector2d(r * std::cos(angle), r * std::sin(angle)), jacobian);
      if (!(jacobian.determinant() > 0)) return std::max(0.0, outer * (ring - 2) / kRings);
    }
  }
  return outer * (kRings - 1) / kRings;
}

std::optional<UndistortResult> undistort(const Distortion& dist, const Eigen::Vector2d& d, double r_fold,
                                         const UndistortSettings& settings, double r_positive) {
  if (!d.allFinite()) return std::nullopt;
  UndistortResult result;
  const double rho = d.norm();
  int radial_iterations = 0;
  const std::optional<double> r = solve_radius(dist, rho, r_fold, settings, radial_iterations);
  result.iterations = radial_iterations;
  Eigen::Vector2d m = (rho > 0 && r) ? Eigen::Vector2d(d * (*r / rho)) : d;
  if (dist.is_radial_only()) {
    if (!r) return std::nullopt;
    result.m = m;
    result.residual = (dist.apply(m) - d).norm();
    if (!(result.residual <= 10 * settings.tolerance + 1e-15 * rho)) return std::nullopt;
    return result;
  }
  // Tangential and prism terms break the radial symmetry: Newton in 2D with backtracking from the radial guess.
  Eigen::Matrix2d jacobian;
  Eigen::Vector2d residual = dist.apply(m, jacobian) - d;
  for (int it = 1; it <= settings.max_iterations; ++it) {
    result.iterations += 1;
    if (residual.norm() < settings.tolerance) break;
    const double det = jacobian.determinant();
    if (!(std::abs(det) > 1e-300)) return std::nullopt;
    const Eigen::Vector2d step = jacobian.inverse() * residual;
    double scale = 1;
    Eigen::Vector2d candidate;
    Eigen::Vector2d candidate_residual;
    Eigen::Matrix2d candidate_jacobian;
    for (int k = 0; k < 30; ++k, scale *= 0.5) {
      candidate = m - scale * step;
      candidate_residual = dist.apply(candidate, candidate_jacobian) - d;
      if (candidate_residual.norm() < residual.norm()) break;
    }
    if (!(candidate_residual.norm() < residual.norm())) break;  // stalled: judged by the residual below
    m = candidate;
    residual = candidate_residual;
    jacobian = candidate_jacobian;
  }
  result.m = m;
  result.residual = residual.norm();
  if (!(result.residual <= 10 * settings.tolerance + 1e-15 * rho)) return std::nullopt;
  if (!(m.norm() < r_fold)) return std::nullopt;
  if (!(m.norm() < r_positive) && !positive_along_segment(dist, m)) return std::nullopt;
  return result;
}

}  // namespace umbra::camera
