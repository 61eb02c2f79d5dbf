#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "mesh/shapes.hpp"
#include "ortho/ortho.hpp"
#include "plan/acquisition.hpp"
#include "raycast/item_buffer.hpp"
#include "sensor/view_sensor.hpp"
#include "synth/pair_truth.hpp"
#include "triangulate/disparity_points.hpp"

using namespace umbra;
using Eigen::Vector3d;

namespace {

// 200 m of ground at z = 0, a 6 m box 4 m high at the origin.
mesh::TriangleMesh plane_and_box() { return mesh::box_on_ground(100, 3, 4); }

// How far a point is from the plane-and-box surface (ground, roof or walls).
double off_surface(const Vector3d& p) {
  const bool over_box = std::abs(p.x()) <= 3 + 1e-6 && std::abs(p.y()) <= 3 + 1e-6;
  if (!over_box) return std::abs(p.z());
  const double roof = std::abs(p.z() - 4);
  const double wall = std::min(std::abs(std::abs(p.x()) - 3), std::abs(std::abs(p.y()) - 3));
  return std::min(roof, p.z() >= -1e-6 && p.z() <= 4 + 1e-6 ? wall : INFINITY);
}

std::vector<io::View> rectified_pair() {
  const camera::Camera cam(camera::Model::Pinhole, 320, 240, {400, 400, 160, 120});
  plan::StereoPair pair;
  pair.distance = 50;
  pair.base_to_height = 0.3;
  pair.converged = false;
  pair.centred = true;
  return plan::stereo_pair("r", cam, pair);
}

// An along-track line-scanner pair over the scene; `errors`: the platform's attitude errors (JSON) or null.
std::vector<io::View> along_track_pair(const nlohmann::json& errors) {
  const auto dir = std::filesystem::temp_directory_path() / "umbra-triangulate";
  std::filesystem::create_directories(dir);
  const std::string sensor_path = (dir / "line.json").string();
  std::ofstream(sensor_path) << R"({"type": "pushbroom", "focal_length_mm": 20, "line_period_ms": 8,
                                    "arrays": [{"detectors": 300, "pitch_um": 40}]})";
  auto platform = nlohmann::json::parse(R"({"type": "flight_line", "start": [0, 0, 60], "heading_deg": 0, "speed_m_s": 15})");
  if (!errors.is_null()) platform["errors"] = errors;
  return plan::along_track_pair("a", sensor_path, platform, "flight.json", 300, 12, {0, 0, 0});
}

}  // namespace

TEST_CASE("the truth's disparity triangulates onto the model, its DSM is the model's DSM", "[triangulate]") {
  const auto mesh = plane_and_box();
  const raycast::Scene scene(mesh);
  const auto views = rectified_pair();
  const auto left = sensor::make_sensor(views[0], std::nullopt), right = sensor::make_sensor(views[1], std::nullopt);
  const auto truth = synth::pair_truth(scene, *left, *right, raycast::render_item_buffer(scene, *left).depth);
  Image<float> visible_only = truth.disparity;  // the hidden pixels' truth lies behind what hides them
  for (std::size_t i = 0; i < visible_only.pixels.size(); ++i)
    if (truth.visibility.pixels[i] != synth::kPairVisible) visible_only.pixels[i] = NAN;
  const auto t = triangulate::triangulate_disparity(visible_only, *left, *right, {});
  CHECK(t.matches == truth.visible);
  CHECK(t.points.size() == truth.visible);
  CHECK(t.missed == 0);
  double worst = 0;
  for (const auto& p : t.points) worst = std::max(worst, off_surface(p));
  CHECK(worst < 1e-3);  // float disparities: 1e-6 px of 80 px at 50 m
  CHECK(t.median_miss_pixels < 1e-6);  // a rectified pair's rays meet

  const geo::Frame frame = geo::Frame::enu({48.0, 2.0, 100.0});
  const auto grid = ortho::grid_over(mesh, frame, geo::Crs::utm_for(frame.origin()), 0.5);
  const auto model = ortho::render_products(scene, mesh, frame, grid, std::nullopt).dsm;
  const auto dsm = triangulate::rasterise_points(t.points, frame, grid);
  CHECK(dsm.in_grid == t.points.size());
  std::size_t compared = 0, close = 0;
  for (std::size_t i = 0; i < model.pixels.size(); ++i) {
    if (!std::isfinite(dsm.dsm.pixels[i])) continue;
    ++compared;
    close += std::abs(dsm.dsm.pixels[i] - model.pixels[i]) < 1e-3;
  }
  CHECK(compared > 4000);  // 40 x 30 m seen in 0.5 m cells
  CHECK(double(close) / double(compared) > 0.98);  // all but the cells on the box's edges
}

TEST_CASE("an along-track pushbroom pair: rows are its epipolar lines, jitter the algorithm is not told of moves "
          "the points, and is undone when it is", "[triangulate][sensor][slow]") {
  const auto mesh = plane_and_box();
  const raycast::Scene scene(mesh);
  const auto jitter = nlohmann::json::parse(R"({"seed": 3, "roll": {"sinusoids": [{"amplitude_urad": 300, "frequency_hz": 2}]},
                                               "pitch": {"sinusoids": [{"amplitude_urad": 200, "frequency_hz": 3}]}})");
  for (const bool with_jitter : {false, true}) {
    const auto views = along_track_pair(with_jitter ? jitter : nlohmann::json());
    const auto actual_l = sensor::make_sensor(views[0], std::nullopt), actual_r = sensor::make_sensor(views[1], std::nullopt);
    const auto truth = synth::pair_truth(scene, *actual_l, *actual_r, raycast::render_item_buffer(scene, *actual_l).depth,
                                         synth::DisparityAxis::Rows);
    REQUIRE(truth.visible > 20000);
    Image<float> d = truth.disparity;
    for (std::size_t i = 0; i < d.pixels.size(); ++i)
      if (truth.visibility.pixels[i] != synth::kPairVisible) d.pixels[i] = NAN;
    triangulate::TriangulationOptions o;
    o.along_rows = true;
    o.max_miss_pixels = 100;
    const auto nominal_l = sensor::make_sensor(views[0], std::nullopt, sensor::SensorErrors::None);
    const auto nominal_r = sensor::make_sensor(views[1], std::nullopt, sensor::SensorErrors::None);
    const auto told = triangulate::triangulate_disparity(d, *actual_l, *actual_r, o);
    const auto untold = triangulate::triangulate_disparity(d, *nominal_l, *nominal_r, o);
    auto worst = [](const triangulate::Triangulation& t) {
      double w = 0;
      for (const auto& p : t.points) w = std::max(w, off_surface(p));
      return w;
    };
    INFO("jitter: " << with_jitter);
    CHECK(worst(told) < 2e-3);
    if (!with_jitter) {
      CHECK(untold.median_miss_pixels < 1e-6);  // no errors: columns match exactly (a rectified pair)
      CHECK(worst(untold) < 2e-3);
    } else {
      // The rays of one column from a straight flight line share a plane: they still meet, at the wrong place.
      CHECK(worst(untold) > 0.01);  // 300 µrad at 60 m: centimetres
    }
  }
}

TEST_CASE("triangulation refuses a map of the wrong size and counts what it drops", "[triangulate]") {
  const auto views = rectified_pair();
  const auto left = sensor::make_sensor(views[0], std::nullopt), right = sensor::make_sensor(views[1], std::nullopt);
  CHECK_THROWS_AS(triangulate::triangulate_disparity(Image<float>(10, 10, 1, 0), *left, *right, {}), Error);
  Image<float> d(320, 240, 1, NAN);
  d.at(10, 10) = 5000;     // beyond the right image
  // The centred pair's disparity is f·B/Z - f·B/D (f = 400 px, B = 15 m, D = 50 m): -120 px at infinity.
  d.at(20, 20) = -120;     // parallel rays
  d.at(30, 30) = -200;     // rays that meet behind the cameras
  d.at(100, 100) = 0;      // 50 m down: a point
  const auto t = triangulate::triangulate_disparity(d, *left, *right, {});
  CHECK(t.matches == 4);
  CHECK(t.outside == 1);
  CHECK(t.parallel == 2);
  REQUIRE(t.points.size() == 1);
  CHECK(t.points[0].z() == Approx(0).margin(1e-9));
}
