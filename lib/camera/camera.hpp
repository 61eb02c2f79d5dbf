#pragma once
// Camera models behind one interface: project(point_in_cam) -> pixel or nothing, ray(pixel) -> unit direction
// in the camera frame or nothing. The models, their names, ids and parameter orders are COLMAP 3.8's, and so is
// the pixel convention: the centre of the upper-left pixel is at (0.5, 0.5); x right, y down, z forward.
// To add a model: one entry in the table of camera.cpp and its parameter mapping in make_lens().
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "camera/distortion.hpp"

namespace umbra::camera {

enum class Model {
  SimplePinhole,
  Pinhole,
  SimpleRadial,
  Radial,
  OpenCV,
  OpenCVFisheye,
  FullOpenCV,
  FOV,
  SimpleRadialFisheye,
  RadialFisheye,
  ThinPrismFisheye,
};

struct ModelInfo {
  Model model;
  int colmap_id;
  const char* name;         // as COLMAP spells it
  const char* params_info;  // COLMAP's parameter order
  int num_params;
};

const std::vector<ModelInfo>& all_models();
const ModelInfo* find_model(const std::string& name);
const ModelInfo* find_model(int colmap_id);

// How ideal normalised coordinates m relate to a direction in the camera frame.
enum class Projection {
  Perspective,  // m = (x/z, y/z), z > 0 only
  Equidistant,  // m = θ·(x, y)/|(x, y)|, θ the angle to the optical axis, up to 180 degrees
};

// What ray() found, for reporting error against run time.
struct RayReport {
  Eigen::Vector3d direction;
  int iterations = 0;
  double residual_px = 0;
};

// The largest image side any reader or writer of umbra takes (views files, COLMAP models, sensors): 2^20.
inline constexpr int kMaxImageSide = 1 << 20;

class Camera {
 public:
  // Throws umbra::Error naming the parameter when the parameters are not valid for the model.
  Camera(Model model, int width, int height, std::vector<double> params);

  Model model() const { return info_->model; }
  const ModelInfo& info() const { return *info_; }
  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<double>& params() const { return params_; }
  Projection projection() const { return projection_; }

  // Pixel coordinates of a point in the camera frame, or nothing where the model cannot image it
  // (behind a perspective camera, beyond the fold of the distortion, beyond 180 degrees).
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& point_in_cam) const {
    // A lens without distortion, inline as in ray() (texturing projects every sample into every source). The
    // same answers as the general path, whose fold radius is infinite here.
    if (lens_is_ideal_ && !fov_omega_ && projection_ == Projection::Perspective) {
      const Eigen::Vector3d& p = point_in_cam;
      if (!p.allFinite() || !(p.z() > 0)) return std::nullopt;
      const Eigen::Vector2d m = p.head<2>() / p.z();
      if (!(m.squaredNorm() < fold_radius_ * fold_radius_)) return std::nullopt;
      return Eigen::Vector2d(fx_ * m.x() + cx_, fy_ * m.y() + cy_);
    }
    return project_through_lens(point_in_cam);
  }
  // The same projection with other values of this model's parameters (as many as params()) and this camera's
  // fold radius: what a refinement of the intrinsics differentiates. Cheap, and validates nothing.
  std::optional<Eigen::Vector2d> project_with(const double* params, const Eigen::Vector3d& point_in_cam) const;
  // Unit direction of the ray through a pixel position, or nothing where the distortion folds or the
  // inverse does not converge.
  std::optional<Eigen::Vector3d> ray(const Eigen::Vector2d& pixel) const {
    // A lens without distortion: the ray in closed form, inline (it is cast for every pixel of every image).
    // Reciprocals: one division a ray instead of five (7% of a small scene's primary rays).
    if (lens_is_ideal_ && !fov_omega_ && projection_ == Projection::Perspective) {
      const Eigen::Vector3d d((pixel.x() - cx_) * inverse_fx_, (pixel.y() - cy_) * inverse_fy_, 1);
      return Eigen::Vector3d(d * (1 / d.norm()));
    }
    return ray_through_lens(pixel);
  }
  // The same with the inverse's iterations reported, under `settings` (a looser tolerance: error against run time).
  std::optional<RayReport> ray_report(const Eigen::Vector2d& pixel, const UndistortSettings& settings = {}) const;

  // Largest ideal radius |m| that the model images without folding.
  double fold_radius() const { return fold_radius_; }

 private:
  std::optional<Eigen::Vector3d> ray_through_lens(const Eigen::Vector2d& pixel) const;
  std::optional<Eigen::Vector2d> project_through_lens(const Eigen::Vector3d& point_in_cam) const;
  Eigen::Vector2d distort(const Eigen::Vector2d& m) const;
  std::optional<UndistortResult> undistort(const Eigen::Vector2d& d, const UndistortSettings& settings) const;

  const ModelInfo* info_;
  int width_, height_;
  std::vector<double> params_;
  Projection projection_ = Projection::Perspective;
  double fx_ = 0, fy_ = 0, cx_ = 0, cy_ = 0;
  double inverse_fx_ = 0, inverse_fy_ = 0;
  Distortion distortion_;
  bool lens_is_ideal_ = false;  // no distortion terms (and no FOV law): project and ray skip the lens
  std::optional<double> fov_omega_;  // the FOV model's own radial law
  double fold_radius_ = 0;
  double jacobian_positive_radius_ = 0;  // see camera::jacobian_positive_radius
};

// Centre of pixel (column, row) in COLMAP's convention.
inline Eigen::Vector2d pixel_center(int column, int row) { return {column + 0.5, row + 0.5}; }

}  // namespace umbra::camera
