#include <catch2/catch.hpp>

#include <cmath>

#include "core/ncc_shift.hpp"
#include "mesh/shapes.hpp"
#include "platform/platform_errors.hpp"
#include "raycast/item_buffer.hpp"
#include "sensor/platform_sensor.hpp"
#include "synth/ground_truth_points.hpp"
#include "synth/render.hpp"

using namespace umbra;
using Eigen::Vector3d;
using nlohmann::json;

namespace {

// Ground with a texture of several scales (periods of 6 to 40 cm): a pushbroom at 2 cm per pixel correlates on it.
double ground_texture(const Vector3d& x) {
  return 0.5 + 0.12 * std::sin(2 * M_PI * x.x() / 0.31) * std::cos(2 * M_PI * x.y() / 0.43) +
         0.1 * std::sin(2 * M_PI * (x.x() + 0.6 * x.y()) / 0.17) + 0.06 * std::cos(2 * M_PI * (x.y() - 0.3 * x.x()) / 0.061);
}

mesh::TriangleMesh plane(double half) {
  mesh::TriangleMesh m;
  m.vertices = {{-half, -half, 0}, {half, -half, 0}, {half, half, 0}, {-half, half, 0}};
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  m.object_ids = {0, 0};
  m.source_faces = {0, 1};
  return m;
}

// A nadir photo of the ground at 1 cm per pixel: the texture at each pixel's centre ray.
synth::Source nadir_photo(const raycast::Scene& scene) {
  const Rigid3 cam_from_world{Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Vector3d::UnitX())), {0, 0, 100}};
  auto sensor = std::make_unique<sensor::CentralSensor>(
      camera::Camera(camera::Model::Pinhole, 1400, 1400, {10000, 10000, 700, 700}), cam_from_world);
  return synth::textured_source(scene, std::move(sensor), "nadir", ground_texture);
}

}  // namespace

TEST_CASE("a roll jitter shows in the rendered image as the cross-track shift the displacement truth predicts",
          "[synth][sensor][slow]") {
  const auto mesh = plane(20);
  const raycast::Scene scene(mesh);
  std::vector<synth::Source> sources;
  sources.push_back(nadir_photo(scene));
  const synth::SourceSet set{&sources[0]};
  const auto defaults = synth::face_defaults(set, mesh.num_faces());
  // 400 detectors of 10 µm behind 50 mm at 100 m: 2 cm per pixel; 10 m/s and 2 ms per line: square pixels.
  const auto fp = camera::FocalPlane::from_json(
      json::parse(R"({"type": "pushbroom", "focal_length_mm": 50, "line_period_ms": 2,
                      "arrays": [{"detectors": 400, "pitch_um": 10}]})"), "line.json");
  auto nominal = std::make_shared<platform::FlightLine>(Vector3d(0, 0, 100), Vector3d(0, 10, 0), Vector3d::UnitZ(),
                                                        platform::Pointing{});
  platform::PlatformErrors errors;
  errors.roll.sinusoids = {{400, 3, 10}};  // 400 µrad: 2 px at f / pitch = 5000 px per radian
  auto perturbed = std::make_shared<platform::PerturbedTrajectory>(nominal, errors, -1, 1);
  const sensor::PlatformSensor ideal(fp, nominal, Rigid3{}, 400, -0.4);
  const sensor::PlatformSensor actual(fp, perturbed, Rigid3{}, 400, -0.4);
  synth::RenderOptions options;
  options.supersampling = 2;
  options.layers.depth = true;
  options.layers.face = true;
  const auto ideal_image = synth::render_view(scene, ideal, set, defaults, options);
  const auto actual_image = synth::render_view(scene, actual, set, defaults, options);
  const auto truth = synth::ground_truth_points(scene, actual, &ideal, actual_image.face, actual_image.depth, std::nullopt);

  double worst_image = 0, worst_truth = 0;
  const int band = 8;
  for (int y0 = 8; y0 + band <= 392; y0 += 24) {
    // The band of rows in both images (columns 20..380 away from the ends), and what the truth says of it.
    // The shift search's interior window leaves out `radius` rows and columns at each border: the band is padded.
    const int radius = 4, rows = band + 2 * radius;
    Image<float> fixed(360, rows, 1), moving(360, rows, 1);
    Image<std::uint8_t> use(360, rows, 1, 1);
    for (int y = 0; y < rows; ++y)
      for (int x = 0; x < 360; ++x) {
        fixed.at(x, y) = ideal_image.image.at(x + 20, y0 - radius + y);
        moving.at(x, y) = actual_image.image.at(x + 20, y0 - radius + y);
      }
    double predicted = 0, from_truth = 0;
    for (int y = 0; y < band; ++y) {
      const double roll = perturbed->angles_rad(actual.time_of_row(y0 + y + 0.5)).x();
      predicted += roll * 50 / 0.01 / band;  // roll > 0 looks left: +columns
      for (int x = radius; x < 360 - radius; ++x)
        from_truth += truth.displacement.at(x + 20, y0 + y, 0) / ((360.0 - 2 * radius) * band);
    }
    const auto shift = ncc_shift_search(fixed, moving, use, radius, ShiftWindow::Interior);
    INFO("rows " << y0 << ": predicted " << predicted << " px, truth " << from_truth << ", image " << -shift.best_dx);
    // actual(c) sees what ideal sees at c + d: the actual image is the ideal one moved by -d.
    worst_image = std::max(worst_image, std::abs(-shift.best_dx - predicted));
    worst_truth = std::max(worst_truth, std::abs(from_truth - predicted));
    CHECK(std::abs(shift.best_dy) < 0.15);
  }
  CHECK(worst_truth < 0.01);
  CHECK(worst_image < 0.15);
}

TEST_CASE("ground truth from an orbit lies on the surface to the micrometre", "[synth][sensor]") {
  // 694 km above a plane, 10 m pixels: the float range Embree returns is off by up to 0.1 m there, so a ground
  // point from it lies off the plane; from the face's plane met in double it lies on it.
  const auto ground = mesh::ground_grid(2000, 8);
  const raycast::Scene scene(ground);
  const Rigid3 cam_from_world{Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Vector3d::UnitX())), {0, 0, 694e3}};
  const sensor::CentralSensor sensor(camera::Camera(camera::Model::Pinhole, 300, 300, {69400, 69400, 150, 150}),
                                     cam_from_world);
  const auto buffer = raycast::render_item_buffer(scene, sensor, {});
  const auto truth = synth::ground_truth_points(scene, sensor, nullptr, buffer.ids, buffer.depth, std::nullopt);
  double worst_height = 0;
  std::size_t points = 0;
  for (int y = 0; y < 300; ++y)
    for (int x = 0; x < 300; ++x) {
      if (buffer.ids.at(x, y) == 0) continue;
      ++points;
      worst_height = std::max(worst_height, std::abs(truth.ground.at(x, y, 2)));
    }
  CHECK(points == 300u * 300u);
  CHECK(worst_height < 1e-6);
}

TEST_CASE("a nadir pushbroom sees the ground in every column, whatever its heading", "[synth][sensor]") {
  // The README's pushbroom lost columns 384-399 at headings 0, 90 and 270 degrees: the packets next to nadir,
  // whose along-track direction components are +-1e-19.
  const auto ground = mesh::ground_grid(60, 16);
  const raycast::Scene scene(ground);
  const auto fp = camera::FocalPlane::from_json(
      json::parse(R"({"type": "pushbroom", "focal_length_mm": 62.5, "line_period_ms": 7.4,
                      "arrays": [{"detectors": 800, "pitch_um": 6.5}]})"), "line.json");
  for (const double heading_deg : {0.0, 90.0, 180.0, 270.0, 0.001, 45.0}) {
    const double h = heading_deg * M_PI / 180;
    auto line = std::make_shared<platform::FlightLine>(Vector3d(0, 0, 500), 70 * Vector3d(std::sin(h), std::cos(h), 0),
                                                       Vector3d::UnitZ(), platform::Pointing{});
    const sensor::PlatformSensor sensor(fp, line, Rigid3{}, 200, -0.74);
    const auto buffer = raycast::render_item_buffer(scene, sensor, {});
    std::size_t missed = 0;
    for (const auto id : buffer.ids.pixels) missed += id == 0;
    INFO("heading " << heading_deg << " deg");
    CHECK(missed == 0);
  }
}
