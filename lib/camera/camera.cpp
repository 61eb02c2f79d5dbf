#include "camera/camera.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace umbra::camera {

namespace {

const std::vector<ModelInfo> kModels = {
    {Model::SimplePinhole, 0, "SIMPLE_PINHOLE", "f, cx, cy", 3},
    {Model::Pinhole, 1, "PINHOLE", "fx, fy, cx, cy", 4},
    {Model::SimpleRadial, 2, "SIMPLE_RADIAL", "f, cx, cy, k", 4},
    {Model::Radial, 3, "RADIAL", "f, cx, cy, k1, k2", 5},
    {Model::OpenCV, 4, "OPENCV", "fx, fy, cx, cy, k1, k2, p1, p2", 8},
    {Model::OpenCVFisheye, 5, "OPENCV_FISHEYE", "fx, fy, cx, cy, k1, k2, k3, k4", 8},
    {Model::FullOpenCV, 6, "FULL_OPENCV", "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6", 12},
    {Model::FOV, 7, "FOV", "fx, fy, cx, cy, omega", 5},
    {Model::SimpleRadialFisheye, 8, "SIMPLE_RADIAL_FISHEYE", "f, cx, cy, k", 4},
    {Model::RadialFisheye, 9, "RADIAL_FISHEYE", "f, cx, cy, k1, k2", 5},
    {Model::ThinPrismFisheye, 10, "THIN_PRISM_FISHEYE", "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, sx1, sy1", 12},
};

// COLMAP's FOV radial factor, with its own series near ω = 0 and r = 0, so that projections match COLMAP's.
double fov_factor(double omega, double radius2) {
  constexpr double kEpsilon = 1e-4;
  const double omega2 = omega * omega;
  if (omega2 < kEpsilon) return (omega2 * radius2) / 3 - omega2 / 12 + 1;
  if (radius2 < kEpsilon) {
    const double t = std::tan(omega / 2);
    return (-2 * t * (4 * radius2 * t * t - 3)) / (3 * omega);
  }
  const double radius = std::sqrt(radius2);
  return std::atan(radius * 2 * std::tan(omega / 2)) / (radius * omega);
}

// Inverse of ρ(r) = r·fov_factor(r²): the closed form of the exact law as a start, then Newton on COLMAP's law.
std::optional<double> fov_radius(double omega, double rho, const UndistortSettings& settings, int& iterations) {
  iterations = 0;
  if (rho == 0) return 0.0;
  double r = rho;
  if (omega * omega >= 1e-4) {
    if (!(rho * omega < M_PI / 2)) return std::nullopt;  // beyond the image of the half space in front
    r = std::tan(rho * omega) / (2 * std::tan(omega / 2));
  }
  for (iterations = 1; iterations <= settings.max_iterations; ++iterations) {
    const double f = r * fov_factor(omega, r * r) - rho;
    if (std::abs(f) < settings.tolerance) return r;
    const double h = 1e-7 * std::max(r, 1e-3);
    const double slope = ((r + h) * fov_factor(omega, (r + h) * (r + h)) -
                          (r - h) * fov_factor(omega, (r - h) * (r - h))) / (2 * h);
    if (!(slope > 0)) return std::nullopt;
    r -= f / slope;
    if (!(r >= 0)) return std::nullopt;
  }
  return std::nullopt;
}

struct Lens {
  double fx, fy, cx, cy;
  Projection projection;
  Distortion distortion;
  std::optional<double> fov_omega;
};

Lens make_lens(Model model, const double* p) {
  Lens lens{0, 0, 0, 0, Projection::Perspective, {}, std::nullopt};
  const bool one_focal = model == Model::SimplePinhole || model == Model::SimpleRadial || model == Model::Radial ||
                         model == Model::SimpleRadialFisheye || model == Model::RadialFisheye;
  std::size_t extra = 0;
  if (one_focal) {
    lens.fx = lens.fy = p[0];
    lens.cx = p[1];
    lens.cy = p[2];
    extra = 3;
  } else {
    lens.fx = p[0];
    lens.fy = p[1];
    lens.cx = p[2];
    lens.cy = p[3];
    extra = 4;
  }
  auto e = [&](std::size_t i) { return p[extra + i]; };
  Distortion& d = lens.distortion;
  switch (model) {
    case Model::SimplePinhole:
    case Model::Pinhole:
      break;
    case Model::SimpleRadial:
      d.radial_num = {e(0), 0, 0, 0};
      break;
    case Model::Radial:
      d.radial_num = {e(0), e(1), 0, 0};
      break;
    case Model::OpenCV:
      d.radial_num = {e(0), e(1), 0, 0};
      d.p1 = e(2);
      d.p2 = e(3);
      break;
    case Model::FullOpenCV:
      d.radial_num = {e(0), e(1), e(4), 0};
      d.radial_den = {e(5), e(6), e(7)};
      d.p1 = e(2);
      d.p2 = e(3);
      break;
    case Model::FOV:
      lens.fov_omega = e(0);
      break;
    case Model::OpenCVFisheye:
      lens.projection = Projection::Equidistant;
      d.radial_num = {e(0), e(1), e(2), e(3)};
      break;
    case Model::SimpleRadialFisheye:
      lens.projection = Projection::Equidistant;
      d.radial_num = {e(0), 0, 0, 0};
      break;
    case Model::RadialFisheye:
      lens.projection = Projection::Equidistant;
      d.radial_num = {e(0), e(1), 0, 0};
      break;
    case Model::ThinPrismFisheye:
      lens.projection = Projection::Equidistant;
      d.radial_num = {e(0), e(1), e(4), e(5)};
      d.p1 = e(2);
      d.p2 = e(3);
      d.sx1 = e(6);
      d.sy1 = e(7);
      break;
  }
  return lens;
}

// Values no lens has: a focal length over 1000 image sides (a field of view under 0.06 degree), a principal point
// more than 10 image sides outside the image, a distortion coefficient beyond 1000 (normalised units).
void check_plausible(const ModelInfo& info, int width, int height, const std::vector<double>& params, const Lens& lens) {
  const double side = std::max(width, height);
  auto refuse = [&](const std::string& what) { throw Error(std::string(info.name) + ": " + what); };
  if (lens.fx > 1000 * side || lens.fy > 1000 * side)
    refuse("a focal length of " + shown(std::max(lens.fx, lens.fy)) + " px is over 1000 times the image's side");
  if (lens.fx < side / 1000 || lens.fy < side / 1000)
    refuse("a focal length of " + shown(std::min(lens.fx, lens.fy)) + " px is under a thousandth of the image's side");
  if (std::abs(lens.cx - width / 2.0) > 10.5 * width || std::abs(lens.cy - height / 2.0) > 10.5 * height)
    refuse("the principal point (" + shown(lens.cx) + ", " + shown(lens.cy) + ") is more than 10 image sides away");
  std::istringstream names(info.params_info);
  std::string name;
  for (std::size_t i = 0; i < params.size() && std::getline(names, name, ','); ++i) {
    name.erase(0, name.find_first_not_of(' '));
    const bool lens_term = name == "f" || name == "fx" || name == "fy" || name == "cx" || name == "cy" || name == "omega";
    if (!lens_term && std::abs(params[i]) > 1000)
      refuse("distortion coefficient " + name + " = " + shown(params[i]) + " is beyond 1000");
  }
}

}  // namespace

const std::vector<ModelInfo>& all_models() { return kModels; }

const ModelInfo* find_model(const std::string& name) {
  for (const auto& m : kModels)
    if (name == m.name) return &m;
  return nullptr;
}

const ModelInfo* find_model(int colmap_id) {
  for (const auto& m : kModels)
    if (m.colmap_id == colmap_id) return &m;
  return nullptr;
}

Camera::Camera(Model model, int width, int height, std::vector<double> params)
    : info_(&kModels.at(static_cast<std::size_t>(model))), width_(width), height_(height),
      params_(std::move(params)) {
  if (width_ <= 0 || height_ <= 0 || width_ > kMaxImageSide || height_ > kMaxImageSide)
    throw Error(std::string(info_->name) + ": image size must be 1 to " + std::to_string(kMaxImageSide) +
                " pixels a side, got " + std::to_string(width_) + "x" + std::to_string(height_));
  if (static_cast<int>(params_.size()) != info_->num_params) {
    std::ostringstream msg;
    msg << info_->name << " needs " << info_->num_params << " values (" << info_->params_info << "), got "
        << params_.size();
    throw Error(msg.str());
  }
  for (std::size_t i = 0; i < params_.size(); ++i)
    if (!std::isfinite(params_[i]))
      throw Error(std::string(info_->name) + ": parameter " + std::to_string(i + 1) + " of (" + info_->params_info +
                  ") is not a finite number");
  const Lens lens = make_lens(model, params_.data());
  if (!(lens.fx > 0) || !(lens.fy > 0))
    throw Error(std::string(info_->name) + ": focal lengths must be positive");
  if (lens.fov_omega && !(*lens.fov_omega >= 0 && *lens.fov_omega < M_PI))
    throw Error(std::string(info_->name) + ": omega must be in [0, pi), got " + std::to_string(*lens.fov_omega));
  check_plausible(*info_, width_, height_, params_, lens);
  fx_ = lens.fx;
  fy_ = lens.fy;
  inverse_fx_ = 1 / fx_;
  inverse_fy_ = 1 / fy_;
  cx_ = lens.cx;
  cy_ = lens.cy;
  projection_ = lens.projection;
  distortion_ = lens.distortion;
  fov_omega_ = lens.fov_omega;

  const double corner = std::hypot(std::max(cx_, width_ - cx_) / fx_, std::max(cy_, height_ - cy_) / fy_);
  lens_is_ideal_ = distortion_.is_identity();  // the FOV law is checked before it wherever it is used
  if (projection_ == Projection::Equidistant) {
    fold_radius_ = camera::fold_radius(distortion_, M_PI);
  } else if (fov_omega_) {
    fold_radius_ = std::numeric_limits<double>::infinity();  // atan law: monotonic over the whole half space
  } else {
    // Search the fold well beyond the image: barrel distortion maps large ideal radii into the frame.
    fold_radius_ = lens_is_ideal_ ? std::numeric_limits<double>::infinity()
                                             : camera::fold_radius(distortion_, std::max(10.0, 8 * corner));
  }
  // Only tangential and prism terms need the Jacobian walked per pixel; the image's own disk is checked once here.
  if (!fov_omega_ && !distortion_.is_radial_only()) {
    const double ideal_corner = projection_ == Projection::Equidistant ? M_PI : 2 * corner;
    jacobian_positive_radius_ = camera::jacobian_positive_radius(distortion_, fold_radius_, ideal_corner);
  }
}

Eigen::Vector2d Camera::distort(const Eigen::Vector2d& m) const {
  if (fov_omega_) return m * fov_factor(*fov_omega_, m.squaredNorm());
  if (lens_is_ideal_) return m;
  return distortion_.apply(m);
}

std::optional<UndistortResult> Camera::undistort(const Eigen::Vector2d& d, const UndistortSettings& settings) const {
  if (fov_omega_) {
    UndistortResult result;
    const double rho = d.norm();
    const auto r = fov_radius(*fov_omega_, rho, settings, result.iterations);
    if (!r) return std::nullopt;
    result.m = rho > 0 ? Eigen::Vector2d(d * (*r / rho)) : d;
    result.residual = (distort(result.m) - d).norm();
    return result;
  }
  if (lens_is_ideal_) return UndistortResult{d, 0, 0.0};
  return camera::undistort(distortion_, d, fold_radius_, settings, jacobian_positive_radius_);
}

namespace {

// Ideal normalised coordinates of a point in the camera frame, or nothing where the projection has none.
std::optional<Eigen::Vector2d> ideal_coordinates(Projection projection, const Eigen::Vector3d& p) {
  if (!p.allFinite()) return std::nullopt;
  if (projection == Projection::Perspective) {
    if (!(p.z() > 0)) return std::nullopt;
    return Eigen::Vector2d(p.head<2>() / p.z());
  }
  const double rxy = p.head<2>().norm();
  const double theta = std::atan2(rxy, p.z());
  if (rxy == 0) {
    if (!(p.z() > 0)) return std::nullopt;
    return Eigen::Vector2d::Zero();
  }
  return Eigen::Vector2d(p.head<2>() * (theta / rxy));
}

}  // namespace

std::optional<Eigen::Vector2d> Camera::project_through_lens(const Eigen::Vector3d& p) const {
  const auto m = ideal_coordinates(projection_, p);
  if (!m || !(m->norm() < fold_radius_)) return std::nullopt;
  const Eigen::Vector2d d = distort(*m);
  return Eigen::Vector2d(fx_ * d.x() + cx_, fy_ * d.y() + cy_);
}

std::optional<Eigen::Vector2d> Camera::project_with(const double* params, const Eigen::Vector3d& p) const {
  const Lens lens = make_lens(model(), params);
  const auto m = ideal_coordinates(lens.projection, p);
  if (!m || !(m->norm() < fold_radius_)) return std::nullopt;
  const Eigen::Vector2d d = lens.fov_omega ? Eigen::Vector2d(*m * fov_factor(*lens.fov_omega, m->squaredNorm()))
                                           : lens.distortion.apply(*m);
  return Eigen::Vector2d(lens.fx * d.x() + lens.cx, lens.fy * d.y() + lens.cy);
}

std::optional<RayReport> Camera::ray_report(const Eigen::Vector2d& pixel, const UndistortSettings& settings) const {
  const Eigen::Vector2d d((pixel.x() - cx_) / fx_, (pixel.y() - cy_) / fy_);
  const auto solved = undistort(d, settings);
  if (!solved) return std::nullopt;
  RayReport report;
  report.iterations = solved->iterations;
  report.residual_px = solved->residual * std::max(fx_, fy_);
  const Eigen::Vector2d& m = solved->m;
  if (projection_ == Projection::Perspective) {
    report.direction = Eigen::Vector3d(m.x(), m.y(), 1).normalized();
  } else {
    const double theta = m.norm();
    if (!(theta < M_PI)) return std::nullopt;
    if (theta == 0) {
      report.direction = Eigen::Vector3d(0, 0, 1);
    } else {
      const double s = std::sin(theta) / theta;
      report.direction = Eigen::Vector3d(m.x() * s, m.y() * s, std::cos(theta));
    }
  }
  return report;
}

std::optional<Eigen::Vector3d> Camera::ray_through_lens(const Eigen::Vector2d& pixel) const {
  auto report = ray_report(pixel);
  if (!report) return std::nullopt;
  return report->direction;
}

}  // namespace umbra::camera
