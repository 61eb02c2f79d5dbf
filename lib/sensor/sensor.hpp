#pragma once
// A camera model placed in the scene's frame: what every ray caster and renderer works with. A central camera
// (COLMAP model + pose) has one centre; an RPC sensor has none, its rays come from localizations at two heights.
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "camera/camera.hpp"
#include "camera/rpc.hpp"
#include "core/rigid.hpp"
#include "geo/crs.hpp"
#include "geo/frame.hpp"

namespace umbra::sensor {

struct WorldRay {
  Eigen::Vector3d origin;     // in the scene's frame
  Eigen::Vector3d direction;  // unit
};

// How a sensor sees a scene point: the unit direction from the point back toward the sensor, and the point's
// distance along the sensor's ray (the item buffer's range depth).
struct SightLine {
  Eigen::Vector3d toward_sensor;
  double range = 0;
};

// A point on a surface as a sensor sees it from the surface's front: its pixel and the sight line back.
struct FrontView {
  Eigen::Vector2d pixel;
  SightLine sight;
};

class Sensor {
 public:
  virtual ~Sensor() = default;
  virtual int width() const = 0;
  virtual int height() const = 0;
  // The ray seen through a pixel position (umbra's convention), or nothing where the model has none.
  virtual std::optional<WorldRay> ray(const Eigen::Vector2d& pixel) const = 0;
  // ray() of the n pixel positions marked in `wanted` into out (nothing for the others): one call per packet.
  virtual void rays(const Eigen::Vector2d* pixels, const bool* wanted, int n, std::optional<WorldRay>* out) const;
  // The pixel a scene point images to, or nothing (behind, beyond a fold, outside an RPC's validity box).
  virtual std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& x_world) const = 0;
  // The same, given a pixel near the answer (a neighbour's): sensors whose projection searches start from it.
  virtual std::optional<Eigen::Vector2d> project_near(const Eigen::Vector3d& x_world, const Eigen::Vector2d& guess) const {
    (void)guess;
    return project(x_world);
  }
  // Depth along the optical axis for a hit at `range` along `ray`; nothing for sensors without an axis.
  virtual std::optional<double> axial_depth(const WorldRay& ray, double range) const = 0;
  // The sight line to a point that images at `pixel` (= project(x_world)); by default from ray(pixel).
  virtual std::optional<SightLine> sight(const Eigen::Vector3d& x_world, const Eigen::Vector2d& pixel) const;
  // project() and sight() of a point on a surface with unit normal `normal`; nothing where either has none or
  // where the sensor sees the surface from behind (toward_sensor · normal ≤ 0). Texturing asks this of every
  // source for every sample: a central sensor tests the side first and projects only what faces it.
  virtual std::optional<FrontView> front_view(const Eigen::Vector3d& x_world, const Eigen::Vector3d& normal) const;
  // front_view() of the n points marked in `wanted` into out (nothing for the others): one call per ray packet.
  virtual void front_views(const Eigen::Vector3d* x_world, const Eigen::Vector3d* normal, const bool* wanted, int n,
                           std::optional<FrontView>* out) const;
  // Where the pixel at `pixel` (which sees x, `range` away) lies on the plane through x with unit normal
  // `normal`: per pixel step in x and in y (the columns), the move along the plane's axes u and v (the rows);
  // NaN where there is none. By default the inverse of the projection's Jacobian on the plane (a lens's or an RPC's projection is
  // direct, their rays are searches); a pushbroom, whose projection is the search, takes the rays beside the
  // pixel instead (footprint_from_rays).
  virtual Eigen::Matrix2d footprint_on_plane(const Eigen::Vector2d& pixel, const Eigen::Vector3d& x,
                                             const Eigen::Vector3d& normal, const Eigen::Vector3d& u,
                                             const Eigen::Vector3d& v, double range) const;

 protected:
  Eigen::Matrix2d footprint_from_rays(const Eigen::Vector2d& pixel, const Eigen::Vector3d& x,
                                      const Eigen::Vector3d& normal, const Eigen::Vector3d& u,
                                      const Eigen::Vector3d& v) const;
  // Where the ray meets the plane through x with this normal; nothing where it runs along the plane.
  static std::optional<Eigen::Vector3d> on_plane(const WorldRay& ray, const Eigen::Vector3d& x, const Eigen::Vector3d& normal);
};

// A sensor's pixels per scene unit at x (imaged at `pixel`, `range` away) along the axes u and v (the columns),
// from projecting x moved along each; NaN where a projection fails.
Eigen::Matrix2d projection_on_plane(const Sensor& sensor, const Eigen::Vector3d& x, const Eigen::Vector2d& pixel,
                                    const Eigen::Vector3d& u, const Eigen::Vector3d& v, double range);

class CentralSensor final : public Sensor {
 public:
  CentralSensor(camera::Camera camera, const Rigid3& cam_from_world);
  int width() const override { return camera_.width(); }
  int height() const override { return camera_.height(); }
  std::optional<WorldRay> ray(const Eigen::Vector2d& pixel) const override;
  void rays(const Eigen::Vector2d* pixels, const bool* wanted, int n, std::optional<WorldRay>* out) const override;
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& x_world) const override;
  std::optional<double> axial_depth(const WorldRay& ray, double range) const override;
  std::optional<SightLine> sight(const Eigen::Vector3d& x_world, const Eigen::Vector2d& pixel) const override;
  std::optional<FrontView> front_view(const Eigen::Vector3d& x_world, const Eigen::Vector3d& normal) const override;
  void front_views(const Eigen::Vector3d* x_world, const Eigen::Vector3d* normal, const bool* wanted, int n,
                   std::optional<FrontView>* out) const override;
  const Eigen::Vector3d& centre() const { return centre_; }
  const camera::Camera& camera() const { return camera_; }
  const Rigid3& cam_from_world() const { return cam_from_world_; }

 private:
  Eigen::Vector3d in_camera(const Eigen::Vector3d& x_world) const {
    return cam_from_world_rotation_ * x_world + cam_from_world_.translation;
  }
  std::optional<WorldRay> ray_of(const Eigen::Vector2d& pixel) const;
  std::optional<FrontView> front_view_of(const Eigen::Vector3d& x_world, const Eigen::Vector3d& normal) const;

  camera::Camera camera_;
  Rigid3 cam_from_world_;
  // Its rotation as a matrix: 9 multiplications a point against the quaternion's 15 and more.
  Eigen::Matrix3d cam_from_world_rotation_, world_from_cam_rotation_;
  Eigen::Vector3d centre_;
};

// An RPC camera over a georeferenced (ENU) frame. Rays start at the top of the RPC's height range and pass
// through the localization at its bottom; `image_shift` moves the image (a bias correction, pixels).
class RpcSensor final : public Sensor {
 public:
  RpcSensor(camera::RpcCamera rpc, geo::Frame frame, Eigen::Vector2d image_shift = {0, 0});
  int width() const override { return rpc_.width(); }
  int height() const override { return rpc_.height(); }
  std::optional<WorldRay> ray(const Eigen::Vector2d& pixel) const override;
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& x_world) const override;
  std::optional<double> axial_depth(const WorldRay&, double) const override { return std::nullopt; }
  const camera::RpcCamera& rpc() const { return rpc_; }
  // The same sensor with another image shift: its grid of starting points (in the unshifted image) is kept,
  // where a new sensor would localize every node again (a registration's re-renders at trial shifts).
  std::unique_ptr<RpcSensor> with_image_shift(const Eigen::Vector2d& image_shift) const {
    auto out = std::make_unique<RpcSensor>(*this);
    out->image_shift_ = image_shift;
    return out;
  }

 private:
  // Exact localizations at the top and bottom heights every `step` pixels over the image (16, or more so that
  // a side has at most 128 nodes): each ray's Newton iterations start from their bilinear interpolation, not
  // from the RPC's centre (NaN nodes: from the centre).
  struct StartGrid {
    int step = 16, columns = 0, rows = 0;
    std::vector<Eigen::Vector2d> top, bottom;  // (lon, lat) per node, row-major
  };
  std::optional<Eigen::Vector2d> start_at(const std::vector<Eigen::Vector2d>& nodes, const Eigen::Vector2d& at) const;

  camera::RpcCamera rpc_;
  geo::Frame frame_;
  Eigen::Vector2d image_shift_;
  StartGrid start_;
};

// A nadir orthographic camera over a map grid: each cell looks straight down (along the ellipsoid normal) from
// top_m to bottom_m above the ellipsoid. Pixel (u, v) is map position x0 + u·cell, y0 - v·cell.
class OrthoSensor final : public Sensor {
 public:
  OrthoSensor(geo::MapGrid grid, geo::Frame frame, double top_m, double bottom_m);
  int width() const override { return grid_.width; }
  int height() const override { return grid_.height; }
  std::optional<WorldRay> ray(const Eigen::Vector2d& pixel) const override;
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& x_world) const override;
  std::optional<double> axial_depth(const WorldRay&, double range) const override { return range; }
  const geo::MapGrid& grid() const { return grid_; }

 private:
  geo::MapGrid grid_;
  geo::Frame frame_;
  double top_, bottom_;
};

// The point closest (least squares) to two or more rays: a feature picked in several views. Throws
// umbra::Error with fewer than two rays or rays that are nearly parallel (no depth).
struct Triangulated {
  Eigen::Vector3d point;
  double rms_distance;  // of the point from the rays
  double max_angle_deg; // the widest angle between the rays (the baseline's strength)
};
Triangulated triangulate(const std::vector<WorldRay>& rays);

}  // namespace umbra::sensor
