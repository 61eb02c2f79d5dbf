#pragma once
// The lens distortion shared by COLMAP's models: d = m·N(s)/D(s) + tangential(m) + thin prism(m), s = |m|²,
// acting on ideal normalised coordinates m. For perspective models m = (x/z, y/z); for the fisheye models
// m = θ·(x, y)/|(x, y)| (equidistant), which is what COLMAP's fisheye formulas reduce to.
#include <Eigen/Core>
#include <array>
#include <optional>

namespace umbra::camera {

struct Distortion {
  std::array<double, 4> radial_num{0, 0, 0, 0};  // coefficients of s, s², s³, s⁴ in N(s) = 1 + ...
  std::array<double, 3> radial_den{0, 0, 0};     // coefficients of s, s², s³ in D(s) = 1 + ...
  double p1 = 0, p2 = 0;                         // tangential
  double sx1 = 0, sy1 = 0;                       // thin prism

  bool is_radial_only() const { return p1 == 0 && p2 == 0 && sx1 == 0 && sy1 == 0; }
  bool is_identity() const;

  Eigen::Vector2d apply(const Eigen::Vector2d& m) const;
  Eigen::Vector2d apply(const Eigen::Vector2d& m, Eigen::Matrix2d& jacobian) const;

  // Radial factor N(s)/D(s) and the distorted radius ρ(r) = r·N(r²)/D(r²) with its derivative.
  double radial_factor(double s) const;
  double distorted_radius(double r, double* derivative = nullptr) const;
};

struct UndistortResult {
  Eigen::Vector2d m;
  int iterations = 0;
  double residual = 0;  // |apply(m) - d| in normalised units
};

// Settings of the iterative inverse. Every run is bounded and reports failure instead of a wrong answer.
struct UndistortSettings {
  int max_iterations = 100;
  double tolerance = 1e-13;  // on |apply(m) - d|, normalised units (about 1e-10 px at f = 1000)
};

// Largest radius from the centre up to which the radial part is monotonic (the fold), searched up to r_limit.
// Returns r_limit when it does not fold before.
double fold_radius(const Distortion& dist, double r_limit);

// A radius within which the Jacobian of apply() was found positive on a dense polar grid (256 rings x 256 rays
// up to min(r_fold, r_limit), one ring's step of margin): inside it, undistort() need not walk the segment.
// 0 when the grid finds a non-positive Jacobian on the first ring.
double jacobian_positive_radius(const Distortion& dist, double r_fold, double r_limit);

// Solves apply(m) = d for the m on the unfolded sheet (|m| < r_fold, Jacobian positive from the centre to m).
// r_positive: a radius from jacobian_positive_radius() (0: check every segment).
std::optional<UndistortResult> undistort(const Distortion& dist, const Eigen::Vector2d& d, double r_fold,
                                         const UndistortSettings& settings = {}, double r_positive = 0);

}  // namespace umbra::camera
