#include "sensor/view_sensor.hpp"

#include "core/error.hpp"
#include "platform/platform_errors.hpp"
#include "platform/platform_file.hpp"
#include "sensor/platform_sensor.hpp"

namespace umbra::sensor {

namespace {

constexpr double kCentreSearchS = 600;  // how far from the platform's t = 0 centre_on looks
constexpr double kErrorMarginS = 1;     // the errors' random walks run this much beyond the image's times

Rigid3 scene_from_platform(const io::View& view, const platform::Trajectory& trajectory,
                           const std::optional<geo::Frame>& frame) {
  if (trajectory.coordinates() == platform::Coordinates::Scene) return Rigid3{};
  if (!frame || !frame->georeferenced() || !frame->cartesian())
    throw Error("view '" + view.name + "': its platform is in ECEF coordinates; give the scene's frame file "
                "(--frame, enu or ecef)");
  return *geo::rigid_between(geo::Frame::ecef(), *frame);
}

double start_time(const io::View& view, const camera::FocalPlane& focal_plane, const platform::Trajectory& nominal,
                  const Rigid3& scene_from_platform) {
  const auto& pc = *view.platform_camera;
  const double period = focal_plane.line_period_s(), rows = view.height();
  if (pc.start_time_s) return *pc.start_time_s;
  if (!pc.centre_on) return -0.5 * rows * period;
  const auto t = time_seeing(focal_plane, nominal, scene_from_platform, *pc.centre_on, -kCentreSearchS, kCentreSearchS);
  if (!t)
    throw Error("view '" + view.name + "': centre_on: the sensor's line does not see that point within " +
                std::to_string(kCentreSearchS) + " s of the platform's t = 0");
  return *t - 0.5 * rows * period;
}

std::unique_ptr<Sensor> make_platform_sensor(const io::View& view, const std::optional<geo::Frame>& frame,
                                             SensorErrors errors) {
  const auto& pc = *view.platform_camera;
  const auto file = platform::platform_from_json(pc.platform, pc.platform_where, frame);
  const Rigid3 to_scene = scene_from_platform(view, *file.nominal, frame);
  const camera::FocalPlane ideal = pc.focal_plane->without_errors();
  const double start = start_time(view, ideal, *file.nominal, to_scene);
  std::shared_ptr<const platform::Trajectory> trajectory = file.nominal;
  if (errors == SensorErrors::AsGiven && file.errors.any()) {
    const double end = start + view.height() * ideal.line_period_s();
    try {
      trajectory = std::make_shared<platform::PerturbedTrajectory>(file.nominal, file.errors, start - kErrorMarginS,
                                                                   end + kErrorMarginS);
    } catch (const Error& e) {  // the errors are the platform file's, their time span the view's
      throw Error(pc.platform_where + ": errors of view '" + view.name + "': " + e.what());
    }
  }
  return std::make_unique<PlatformSensor>(errors == SensorErrors::AsGiven ? *pc.focal_plane : ideal, trajectory,
                                          to_scene, pc.lines, start);
}

}  // namespace

std::unique_ptr<Sensor> make_sensor(const io::View& view, const std::optional<geo::Frame>& frame, SensorErrors errors) {
  if (view.camera) return std::make_unique<CentralSensor>(*view.camera, view.cam_from_world);
  if (view.platform_camera) return make_platform_sensor(view, frame, errors);
  if (!view.rpc) throw Error("view '" + view.name + "' has no camera");
  if (!frame)
    throw Error("view '" + view.name + "' has an RPC camera: give the scene's frame file (--frame) so that its "
                "geodetic coordinates can be put in the scene");
  return std::make_unique<RpcSensor>(*view.rpc, *frame, view.rpc_image_shift);
}

}  // namespace umbra::sensor
