// The files that describe a sensor that does not exist yet and what it is asked to do: the first byte picks a
// sensor file (focal plane, detectors, lens), a platform file (flight line, orbit or samples, with its errors),
// a dataset's settings file or a shadow-pairs file. What a reader accepts is then used as the tools use it (a
// detector's direction, the platform's pose along its errors, a pair's ray onto a mesh), so that values the
// reader lets through cannot fail later either.
#include <array>
#include <cmath>

#include "camera/focal_plane.hpp"
#include "core/error.hpp"
#include "core/json_reader.hpp"
#include "dataset/settings.hpp"
#include "fuzz_input.hpp"
#include "geo/frame.hpp"
#include "mesh/shapes.hpp"
#include "platform/platform_errors.hpp"
#include "platform/platform_file.hpp"
#include "raycast/scene.hpp"
#include "shadow/shadow_pairs.hpp"

namespace {

using namespace umbra;

void use_focal_plane(const std::string& path) {
  const auto plane = camera::FocalPlane::read(path);
  for (const auto& band : plane.bands()) {
    const auto one = plane.band(band, "fuzz");
    for (const double column : {0.0, 0.5 * one.width(), one.width() - 1.0}) {
      const auto point = one.detector_point({column, 0.0});
      if (!point) continue;
      const auto direction = one.direction(one.ideal(*point));
      (void)one.ideal_of_direction(direction);
    }
  }
}

void use_platform(const std::string& path) {
  static const geo::Frame frame = geo::Frame::enu({30.0, 31.0, 50.0});
  const auto file = platform::platform_from_json(read_json_file(path), path, frame);
  std::shared_ptr<const platform::Trajectory> trajectory = file.nominal;
  double begin = 0, end = 1;
  if (const auto range = trajectory->time_range()) std::tie(begin, end) = *range;
  if (file.errors.any())
    trajectory = std::make_shared<platform::PerturbedTrajectory>(file.nominal, file.errors, begin, std::min(end, begin + 1));
  for (const double t : {begin, 0.5 * (begin + end), end}) (void)trajectory->pose(t);
}

// A flat square of ground seen from above by one view "a": what a pairs file's pixels are cast onto.
void use_shadow_pairs(const std::string& path) {
  static const mesh::TriangleMesh ground = mesh::box_on_ground(20, 2, 3);
  static const raycast::Scene scene(ground);
  static const std::vector<io::View> views = [] {
    io::View v;
    v.name = "a";
    v.camera = camera::Camera(camera::Model::Pinhole, 640, 480, {500, 500, 320, 240});
    v.cam_from_world = Rigid3{};
    v.cam_from_world.rotation = Eigen::Quaterniond(0, 1, 0, 0);  // looking down -z from above
    v.cam_from_world.translation = {0, 0, 30};
    return std::vector<io::View>{v};
  }();
  const auto file = shadow::read_shadow_pairs(path, views, scene, std::nullopt);
  if (file.pairs.size() >= 2) (void)shadow::sun_from_shadow_pairs(file, std::nullopt);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  try {
    switch (data[0] % 4) {
      case 0: use_focal_plane(fuzz::write_file("sensor.json", data + 1, size - 1)); break;
      case 1: use_platform(fuzz::write_file("platform.json", data + 1, size - 1)); break;
      case 2: dataset::read_settings(fuzz::write_file("dataset.json", data + 1, size - 1)); break;
      default: use_shadow_pairs(fuzz::write_file("pairs.json", data + 1, size - 1)); break;
    }
  } catch (const umbra::Error&) {
  }
  return 0;
}
