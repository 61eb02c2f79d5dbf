#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "mesh/shapes.hpp"
#include "plan/acquisition.hpp"
#include "raycast/item_buffer.hpp"
#include "sensor/view_sensor.hpp"
#include "synth/pair_truth.hpp"

using namespace umbra;
using Eigen::Vector3d;

namespace {

// A 200 m ground square at z = 0 with a 6 m box (4 m high) on it at the origin.
mesh::TriangleMesh plane_and_box() { return mesh::box_on_ground(100, 3, 4); }

}  // namespace

TEST_CASE("look_at: the camera sees its target at the principal point, image up toward up", "[plan]") {
  const camera::Camera cam(camera::Model::Pinhole, 640, 480, {500, 500, 320, 240});
  const Rigid3 pose = plan::look_at({10, -30, 20}, {1, 2, 3}, {0, 0, 1});
  const auto centre = cam.project(pose * Vector3d(1, 2, 3));
  REQUIRE(centre);
  CHECK((*centre - Eigen::Vector2d(320, 240)).norm() < 1e-9);
  const auto above = cam.project(pose * Vector3d(1, 2, 4));
  CHECK(above->y() < 240);  // up is up in the image
  CHECK_THROWS_AS(plan::look_at({0, 0, 10}, {0, 0, 0}, {0, 0, 1}), Error);
}

TEST_CASE("a rectified pair over a plane and a box: disparities f·B/Z exactly, occlusions beside the box",
          "[plan][synth]") {
  const auto mesh = plane_and_box();
  const raycast::Scene scene(mesh);
  const camera::Camera cam(camera::Model::Pinhole, 400, 300, {400, 400, 200, 150});
  plan::StereoPair pair;
  pair.distance = 50;
  pair.base_to_height = 0.2;  // B = 10 m
  pair.converged = false;
  const auto views = plan::stereo_pair("s", cam, pair);
  REQUIRE(views.size() == 2);
  const auto a = sensor::make_sensor(views[0], std::nullopt), b = sensor::make_sensor(views[1], std::nullopt);
  const auto buffer = raycast::render_item_buffer(scene, *a);
  const auto truth = synth::pair_truth(scene, *a, *b, buffer.depth);
  double worst_ground = 0, worst_top = 0;
  std::size_t ground = 0, top = 0;
  for (int y = 0; y < 300; ++y)
    for (int x = 0; x < 400; ++x) {
      if (truth.visibility.at(x, y) != synth::kPairVisible) continue;
      CHECK(std::abs(truth.position_in_b.at(x, y, 1) - (y + 0.5)) < 1e-9);  // rectified: same row
      const float d = truth.disparity.at(x, y);
      const std::uint32_t face = buffer.ids.at(x, y) - 1;
      if (face < 2) worst_ground = std::max(worst_ground, std::abs(d - 400.0 * 10 / 50)), ++ground;
      if (face == 2 || face == 3) worst_top = std::max(worst_top, std::abs(d - 400.0 * 10 / 46)), ++top;
    }
  CHECK(ground > 50000);
  CHECK(top > 1000);
  CHECK(worst_ground < 1e-3);
  CHECK(worst_top < 1e-3);
  CHECK(truth.hidden > 100);   // the ground beside the box that the right camera cannot see
  CHECK(truth.outside > 10000);  // a band of A (80 px of disparity wide) beyond the edge of B's image
}

TEST_CASE("a centred rectified pair: the target at both images' centre, disparity f·B/Z - f·B/D", "[plan][synth]") {
  const auto mesh = plane_and_box();
  const raycast::Scene scene(mesh);
  const camera::Camera cam(camera::Model::SimplePinhole, 400, 300, {400, 200, 150});
  plan::StereoPair pair;
  pair.distance = 50;
  pair.base_to_height = 0.6;  // B = 30 m: without the shift the two images would share only 10 % of their width
  pair.converged = false;
  pair.centred = true;
  const auto views = plan::stereo_pair("s", cam, pair);
  for (const auto& v : views) CHECK(v.camera->project(v.cam_from_world * pair.target)->x() == Approx(200).margin(1e-9));
  const auto a = sensor::make_sensor(views[0], std::nullopt), b = sensor::make_sensor(views[1], std::nullopt);
  const auto buffer = raycast::render_item_buffer(scene, *a);
  const auto truth = synth::pair_truth(scene, *a, *b, buffer.depth);
  double worst = 0;
  for (int y = 0; y < 300; ++y)
    for (int x = 0; x < 400; ++x)
      if (truth.visibility.at(x, y) == synth::kPairVisible && buffer.ids.at(x, y) - 1 < 2)
        worst = std::max(worst, double(std::abs(truth.disparity.at(x, y))));  // the ground is at the target's depth
  CHECK(worst < 1e-3);
  CHECK(truth.visible > 100000);
}

TEST_CASE("converged pair and camera path: both see the target centred, the path passes through its key frames",
          "[plan]") {
  const camera::Camera cam(camera::Model::Pinhole, 640, 480, {500, 500, 320, 240});
  plan::StereoPair pair;
  pair.target = {5, 5, 2};
  pair.distance = 80;
  pair.base_to_height = 0.5;
  const auto views = plan::stereo_pair("c", cam, pair);
  for (const auto& v : views) CHECK((*cam.project(v.cam_from_world * pair.target) - Eigen::Vector2d(320, 240)).norm() < 1e-9);
  const Vector3d c0 = camera_center(views[0].cam_from_world), c1 = camera_center(views[1].cam_from_world);
  CHECK((c1 - c0).norm() == Approx(40));
  const std::vector<plan::KeyFrame> keys = {{{-30, -30, 20}, {0, 0, 0}}, {{30, -30, 25}, {0, 0, 0}}, {{30, 30, 15}, {0, 0, 2}}};
  const auto path = plan::camera_path("m", cam, keys, {0, 0, 1}, 61);
  REQUIRE(path.size() == 61);
  CHECK(path[30].name == "m-0030");
  CHECK((camera_center(path[0].cam_from_world) - keys[0].eye).norm() < 1e-9);
  CHECK((camera_center(path[30].cam_from_world) - keys[1].eye).norm() < 1e-9);
  CHECK((camera_center(path[60].cam_from_world) - keys[2].eye).norm() < 1e-9);
  double largest_step = 0;
  for (std::size_t i = 1; i < path.size(); ++i)
    largest_step = std::max(largest_step, path[i].cam_from_world.rotation.angularDistance(path[i - 1].cam_from_world.rotation));
  CHECK(largest_step < 0.1);  // smooth: no frame turns by more than 6 degrees
}

TEST_CASE("an along-track pushbroom pair: both centred on the target, looking 2 x pitch apart", "[plan][sensor]") {
  const auto dir = std::filesystem::temp_directory_path() / "umbra-along-track";
  std::filesystem::create_directories(dir);
  const std::string sensor_path = (dir / "line.json").string();
  std::ofstream(sensor_path) << R"({"type": "pushbroom", "focal_length_mm": 20, "line_period_ms": 4,
                                    "arrays": [{"detectors": 800, "pitch_um": 20}]})";
  const auto platform = nlohmann::json::parse(R"({"type": "flight_line", "start": [0, 0, 40], "heading_deg": 0, "speed_m_s": 10})");
  const auto views = plan::along_track_pair("st", sensor_path, platform, "flight.json", 800, 15, {1, 2, 0});
  REQUIRE(views.size() == 2);
  CHECK(views[0].name == "st-forward");
  std::vector<Vector3d> looks;
  for (const auto& v : views) {
    const auto s = sensor::make_sensor(v, std::nullopt);
    const auto p = s->project({1, 2, 0});
    REQUIRE(p);
    CHECK(p->y() == Approx(400).margin(1e-6));
    looks.push_back(s->ray(*p)->direction);
  }
  CHECK(std::acos(looks[0].dot(looks[1])) * 180 / M_PI == Approx(30).margin(0.05));
  auto pitched = platform;
  pitched["pointing"]["pitch_deg"] = 3;
  CHECK_THROWS_WITH(plan::along_track_pair("st", sensor_path, pitched, "flight.json", 800, 15, {0, 0, 0}),
                    Catch::Contains("flight.json: pointing.pitch_deg is set"));
}
