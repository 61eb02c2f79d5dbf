#include <catch2/catch.hpp>
#include <cmath>

#include "core/error.hpp"
#include "geo/frame.hpp"
#include "io/views.hpp"
#include "platform/platform_errors.hpp"
#include "platform/platform_file.hpp"
#include "sensor/platform_sensor.hpp"
#include "sensor/rpc_fit.hpp"
#include "sensor/ray_height.hpp"
#include "geo/geotiff.hpp"
#include "test_data.hpp"
#include "sensor/view_sensor.hpp"

using namespace umbra;
using nlohmann::json;

namespace {

camera::FocalPlane line_sensor(const char* extra = "") {
  const std::string text = std::string(R"({"type": "pushbroom", "focal_length_mm": 100, "line_period_ms": 1,
      "arrays": [{"detectors": 1000, "pitch_um": 10}])") + extra + "}";
  return camera::FocalPlane::from_json(json::parse(text), "sensor.json");
}

std::shared_ptr<const platform::Trajectory> flight(const char* extra = "") {
  const std::string text =
      std::string(R"({"type": "flight_line", "start": [0, -200, 1000], "heading_deg": 0, "speed_m_s": 50)") + extra + "}";
  return platform::platform_from_json(json::parse(text), "flight.json", std::nullopt).nominal;
}

// The point on the ray through `pixel` at `range`, projected back: how far it lands from `pixel`.
double round_trip_px(const sensor::PlatformSensor& s, const Eigen::Vector2d& pixel, double range) {
  const auto ray = s.ray(pixel);
  REQUIRE(ray);
  const Eigen::Vector3d x = ray->origin + range * ray->direction;
  const auto report = s.project_report(x);
  INFO("pixel " << pixel.transpose() << ": " << report.status_name());
  REQUIRE(report.status == sensor::ProjectionReport::Status::Imaged);
  return (report.pixel - pixel).norm();
}

double worst_round_trip(const sensor::PlatformSensor& s, double range, int steps = 9) {
  double worst = 0;
  for (int i = 0; i < steps; ++i)
    for (int j = 0; j < steps; ++j) {
      const Eigen::Vector2d pixel(0.3 + (s.width() - 0.6) * i / (steps - 1), 0.3 + (s.height() - 0.6) * j / (steps - 1));
      worst = std::max(worst, round_trip_px(s, pixel, range));
    }
  return worst;
}

}  // namespace

TEST_CASE("no errors, straight flight: the linear pushbroom model exactly (Gupta & Hartley 1997)", "[sensor]") {
  const sensor::PlatformSensor s(line_sensor(), flight(), Rigid3{}, 800, -0.4);
  // Body x = north (+y), z = down; the sensor's x = -body y = west, its y = north, z = down. A point is imaged when
  // it is in the line's plane (y equal to the platform's): t = (y + 200) / 50; its column is f·(-x)/(h - z)/pitch.
  double worst = 0;
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(3, -195, 0), Eigen::Vector3d(-41.2, -188.8, 12.5),
                                  Eigen::Vector3d(47.7, -203.9, -30), Eigen::Vector3d(0.001, -200, 500)}) {
    const double t = (x.y() + 200) / 50;
    const Eigen::Vector2d expected(-100 * x.x() / (1000 - x.z()) / 0.01 + 500, (t + 0.4) / 0.001);
    const auto p = s.project(x);
    REQUIRE(p);
    worst = std::max(worst, (*p - expected).norm());
    const auto ray = s.ray(expected);
    REQUIRE(ray);
    const Eigen::Vector3d miss = (x - ray->origin) - (x - ray->origin).dot(ray->direction) * ray->direction;
    CHECK(miss.norm() < 1e-9);
  }
  CHECK(worst < 1e-9);
  CHECK(worst_round_trip(s, 1000) < 1e-6);
  CHECK_FALSE(s.project({0, 500, 0}));    // flown over after the last line
  CHECK_FALSE(s.project({900, -200, 0}));  // beyond the end of the detector line
}

TEST_CASE("round trips below 1e-6 px for every sensor kind with its errors on", "[sensor]") {
  SECTION("airborne pushbroom: detector offsets, lens field, lateral colour, jitter and drift") {
    const auto fp = line_sensor(R"(, "detector_offsets": {"sigma_along_line_um": 1, "sigma_across_line_um": 2, "seed": 4},
        "lens": {"k1": 0.5, "k2": -2, "p1": 1e-4, "p2": -5e-5,
                 "grid": {"x0_mm": -6, "y0_mm": -6, "step_mm": 3, "nx": 5, "ny": 5,
                          "dx_um": [0,1,2,1,0, 1,2,3,2,1, 0,1,2,1,0, -1,0,1,0,-1, 0,0,0,0,0],
                          "dy_um": [1,1,1,1,1, 0,0,0,0,0, 2,1,0,1,2, 0,0,0,0,0, -1,-1,-1,-1,-1]}})");
    CHECK(fp.has_errors());
    platform::PlatformErrors errors;
    errors.roll.sinusoids = {{50, 10, 0}};
    errors.pitch.random_walk = 20;
    errors.across.sinusoids = {{0.05, 3, 45}};
    auto trajectory = std::make_shared<platform::PerturbedTrajectory>(flight(), errors, -1, 1);
    const sensor::PlatformSensor s(fp, trajectory, Rigid3{}, 800, -0.4);
    CHECK(worst_round_trip(s, 1000) < 1e-6);
  }
  SECTION("satellite pushbroom on a 694 km orbit, through the scene's ENU frame") {
    const auto frame = geo::Frame::enu({29.97917, 31.13417, 60});
    const auto fp = camera::FocalPlane::from_json(
        json::parse(R"({"type": "pushbroom", "focal_length_mm": 12905, "line_period_ms": 0.1,
                        "arrays": [{"detectors": 2000, "pitch_um": 13}],
                        "detector_offsets": {"sigma_along_line_um": 0.5, "sigma_across_line_um": 1}})"),
        "pleiades.json");
    const auto orbit = platform::platform_from_json(
        json::parse(R"({"type": "orbit", "altitude_m": 694000, "inclination_deg": 98.2, "pointing": {"roll_deg": 5}})"),
        "orbit.json", frame);
    const sensor::PlatformSensor s(fp, orbit.nominal, *geo::rigid_between(geo::Frame::ecef(), frame), 2000, -0.1);
    CHECK(worst_round_trip(s, 696000) < 1e-6);
  }
  SECTION("area sensor, global and rolling shutter, on the flight line") {
    for (const char* period : {"0", "0.05"}) {
      const auto fp = camera::FocalPlane::from_json(
          json::parse(std::string(R"({"type": "frame", "focal_length_mm": 35, "line_period_ms": )") + period +
                      R"(, "detector": {"columns": 600, "rows": 400, "pitch_um": 6},
                         "lens": {"k1": -0.08, "p2": 2e-4}})"),
          "frame.json");
      const sensor::PlatformSensor s(fp, flight(R"(, "pointing": {"pitch_deg": 30})"), Rigid3{}, 0, 0);
      CHECK(s.height() == 400);
      CHECK(worst_round_trip(s, 900) < 1e-6);
    }
  }
  SECTION("staggered arrays that overlap: round trips away from the overlap, a true pixel inside it") {
    const auto fp = camera::FocalPlane::from_json(
        json::parse(R"({"type": "pushbroom", "focal_length_mm": 100, "line_period_ms": 1,
                        "arrays": [{"detectors": 500, "pitch_um": 10, "centre_mm": [-2.4, -0.05]},
                                   {"detectors": 500, "pitch_um": 10, "centre_mm": [2.4, 0.05]}]})"),
        "staggered.json");
    CHECK(fp.width() == 1000);
    const sensor::PlatformSensor s(fp, flight(), Rigid3{}, 800, -0.4);
    for (const double column : {10.5, 250.2, 470.0, 530.0, 760.7, 999.5})
      CHECK(round_trip_px(s, {column, 400.3}, 1000) < 1e-6);
    // Column 497 (array 0, near its end) sees ground that array 1 also sees near its start (columns 0..20 of it).
    const auto ray = s.ray({497.5, 400.5});
    const Eigen::Vector3d x = ray->origin + 1000 * ray->direction;
    const auto p = s.project(x);
    REQUIRE(p);
    const auto back = s.ray(*p);
    const Eigen::Vector3d miss = (x - back->origin) - (x - back->origin).dot(back->direction) * back->direction;
    CHECK(miss.norm() < 1e-6);
  }
}

TEST_CASE("a known roll jitter shows as a cross-track displacement of its size against the ideal image", "[sensor]") {
  platform::PlatformErrors errors;
  errors.roll.sinusoids = {{100, 7, 20}};  // 100 µrad: 1 px at f / pitch = 10000 px per radian
  auto nominal = flight();
  auto perturbed = std::make_shared<platform::PerturbedTrajectory>(nominal, errors, -1, 1);
  const sensor::PlatformSensor actual(line_sensor(), perturbed, Rigid3{}, 800, -0.4);
  const sensor::PlatformSensor ideal(line_sensor(), nominal, Rigid3{}, 800, -0.4);
  double worst = 0;
  for (double row = 0.5; row < 800; row += 37) {
    const auto ray = actual.ray({500, row});
    const Eigen::Vector3d ground = ray->origin - ray->origin.z() / ray->direction.z() * ray->direction;
    const auto p = ideal.project(ground);
    REQUIRE(p);
    const double roll = perturbed->angles_rad(actual.time_of_row(row)).x();
    worst = std::max(worst, std::abs((p->x() - 500) - roll * 100 / 0.01));  // roll > 0 looks left: +x
    CHECK(std::abs(p->y() - row) < 0.01);  // a roll moves the ground across the track only
  }
  CHECK(worst < 1e-3);
}

TEST_CASE("stiff cases: grazing views, far off-axis lines, near-gimbal attitudes, the ends of an ephemeris",
          "[sensor][stability]") {
  SECTION("roll 85 degrees: the rays are finite, a ground point either projects or is refused") {
    const sensor::PlatformSensor s(line_sensor(), flight(R"(, "pointing": {"roll_deg": 85})"), Rigid3{}, 800, -0.4);
    const auto ray = s.ray({500, 400});
    REQUIRE(ray);
    CHECK(ray->direction.allFinite());
    const Eigen::Vector3d ground = ray->origin - ray->origin.z() / ray->direction.z() * ray->direction;
    CHECK(round_trip_px(s, {500, 400}, (ground - ray->origin).norm()) < 1e-6);
  }
  SECTION("a line 30 mm off the axis of a 100 mm lens") {
    const auto fp = camera::FocalPlane::from_json(
        json::parse(R"({"type": "pushbroom", "focal_length_mm": 100, "line_period_ms": 1,
                        "arrays": [{"detectors": 1000, "pitch_um": 10, "centre_mm": [0, 30]}], "lens": {"k1": 0.2}})"),
        "off-axis.json");
    const sensor::PlatformSensor s(fp, flight(), Rigid3{}, 800, 0.1);
    CHECK(worst_round_trip(s, 1100) < 1e-6);
  }
  SECTION("pitch 89.9 degrees: looking along the track at the horizon") {
    const sensor::PlatformSensor s(line_sensor(), flight(R"(, "pointing": {"pitch_deg": 89.9})"), Rigid3{}, 800, -0.4);
    CHECK(worst_round_trip(s, 5000, 5) < 1e-6);
  }
  SECTION("an ephemeris shorter than the image: no ray, no projection past its ends, no throw") {
    std::vector<platform::TrajectorySample> samples;
    for (int i = 0; i <= 4; ++i)
      samples.push_back({0.1 * i, Eigen::Vector3d(0, -200 + 5.0 * i, 1000),
                         Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                                            Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()))});
    auto ephemeris = std::make_shared<platform::SampledTrajectory>(samples, platform::Coordinates::Scene, 4, "eph");
    const sensor::PlatformSensor s(line_sensor(), ephemeris, Rigid3{}, 800, -0.2);
    CHECK_FALSE(s.ray({500, 100}));  // t = -0.1: before the first sample
    CHECK(s.ray({500, 300}));
    CHECK_FALSE(s.project({0, -205, 0}));  // seen at t = -0.1
    const auto inside = s.project({0, -198, 0});
    REQUIRE(inside);
    CHECK(inside->y() == Approx(240).margin(1e-6));  // t = 0.04 s, 0.24 s after the start
  }
}

TEST_CASE("sensor files: each mistake names the file and the field", "[sensor]") {
  auto error_of = [](const std::string& text) {
    try {
      camera::FocalPlane::from_json(json::parse(text), "s.json");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(error_of(R"({"type": "pushbroom", "focal_length_mm": 100, "line_period_ms": 1,
                          "arrays": [{"detectors": 10, "pitch_um": -3}]})"),
             Catch::Contains("s.json") && Catch::Contains("arrays[0].pitch_um: expected a positive number"));
  CHECK_THAT(error_of(R"({"type": "pushbroom", "focal_length_mm": 100, "line_period_ms": 0,
                          "arrays": [{"detectors": 10, "pitch_um": 3}]})"),
             Catch::Contains("line_period_ms: expected a positive number"));
  CHECK_THAT(error_of(R"({"type": "pushbroom", "focal_length_mm": 100, "line_period_ms": 1,
                          "arrays": [{"detectors": 10, "pitch_um": 3}, {"detectors": 10, "pitch_um": 3, "first_column": 5}]})"),
             Catch::Contains("column 5 already belongs to arrays[0]"));
  CHECK_THAT(error_of(R"({"type": "pushbroom", "focal_length_mm": 100, "line_period_ms": 1,
                          "arrays": [{"detectors": 3, "pitch_um": 10}], "detector_offsets": {"values_um": [[0, 0], [0, 0]]}})"),
             Catch::Contains("expected 3 [along, across] pairs"));
  CHECK_THAT(error_of(R"({"type": "pushbroom", "focal_length_mm": 100, "line_period_ms": 1,
                          "arrays": [{"detectors": 3, "pitch_um": 10}],
                          "detector_offsets": {"values_um": [[0, 0], [-7, 0], [0, 0]]}})"),
             Catch::Contains("swap or overlap"));
  CHECK_THAT(error_of(R"({"type": "slit", "focal_length_mm": 100})"), Catch::Contains("type: expected"));
}

TEST_CASE("a views line with a SENSOR camera: ideal and perturbed sensors of one acquisition", "[sensor]") {
  const json line = json::parse(R"({"name": "pb", "camera": {"model": "SENSOR", "lines": 800,
      "sensor": {"type": "pushbroom", "focal_length_mm": 100, "line_period_ms": 1,
                 "arrays": [{"detectors": 1000, "pitch_um": 10}],
                 "detector_offsets": {"sigma_across_line_um": 3}},
      "platform": {"type": "flight_line", "start": [0, -200, 1000], "heading_deg": 0, "speed_m_s": 50,
                   "errors": {"roll": {"sinusoids": [{"amplitude_urad": 30, "frequency_hz": 5}]}}},
      "centre_on": [0, -180, 0]}})");
  const auto view = io::view_from_json(line, "views.jsonl:1");
  CHECK(view.width() == 1000);
  CHECK(view.height() == 800);
  CHECK(io::view_to_json(view)["camera"] == line["camera"]);
  const auto actual = sensor::make_sensor(view, std::nullopt);
  const auto ideal = sensor::make_sensor(view, std::nullopt, sensor::SensorErrors::None);
  const auto centre = ideal->project({0, -180, 0});
  REQUIRE(centre);
  CHECK(centre->y() == Approx(400).margin(1e-6));  // centre_on puts the point on the middle row
  CHECK(centre->x() == Approx(500).margin(1e-6));
  const auto perturbed = actual->project({0, -180, 0});
  REQUIRE(perturbed);
  CHECK((*perturbed - *centre).norm() > 0.01);
  CHECK((*perturbed - *centre).norm() < 2);
}

TEST_CASE("a fitted RPC reproduces a satellite pushbroom to a small fraction of a pixel, jitter it cannot follow",
          "[sensor][rpc]") {
  const auto frame = geo::Frame::enu({29.97917, 31.13417, 60});
  const auto fp = camera::FocalPlane::from_json(
      json::parse(R"({"type": "pushbroom", "focal_length_mm": 12905, "line_period_ms": 0.1,
                      "arrays": [{"detectors": 1500, "pitch_um": 13}], "lens": {"k1": 2e3}})"),
      "pleiades.json");
  const auto orbit = platform::platform_from_json(
      json::parse(R"({"type": "orbit", "altitude_m": 694000, "inclination_deg": 98.2,
                      "pointing": {"roll_deg": 8, "pitch_deg": -12}})"), "orbit.json", frame);
  const Rigid3 to_scene = *geo::rigid_between(geo::Frame::ecef(), frame);
  const auto t = sensor::time_seeing(fp, *orbit.nominal, to_scene, Eigen::Vector3d::Zero(), -600, 600);
  REQUIRE(t);
  const sensor::PlatformSensor s(fp, orbit.nominal, to_scene, 1500, *t - 0.075);
  sensor::RpcFitOptions options;
  options.min_height_m = 40;
  options.max_height_m = 250;
  const auto fit = sensor::fit_rpc(s, frame, options);
  INFO(fit.json().dump());
  CHECK(fit.check_max_px < 0.01);
  CHECK(fit.fit_rms_px < 0.005);
  // The RPC's pixel for a ground point agrees with the exact model's projection.
  const camera::RpcCamera camera(fit.rpc, s.width(), s.height());
  const auto through = s.ray({700.3, 801.7});
  REQUIRE(through);
  // A ground point inside the fitted height range (the scene is 100 km from the orbit's nadir: its local z
  // plane is far above the ellipsoid there).
  const auto below = frame.geodetic_from_local(through->origin - through->origin.z() / through->direction.z() * through->direction);
  const geo::Geodetic g{below.lat_deg, below.lon_deg, 96};
  const auto exact = s.project(frame.local_from_geodetic(g));
  REQUIRE(exact);
  const auto by_rpc = camera.project({g.lon_deg, g.lat_deg, g.h_m});
  REQUIRE(by_rpc);
  CHECK((by_rpc->pixel - *exact).norm() < 0.01);

  platform::PlatformErrors jitter;
  jitter.roll.sinusoids = {{2, 80, 0}};  // 2 µrad at 80 Hz: about 2 px at 694 km, 12 periods over the image
  auto perturbed = std::make_shared<platform::PerturbedTrajectory>(orbit.nominal, jitter, *t - 1, *t + 1);
  const sensor::PlatformSensor shaky(fp, perturbed, to_scene, 1500, *t - 0.075);
  const auto shaky_fit = sensor::fit_rpc(shaky, frame, options);
  CHECK(shaky_fit.check_max_px > 0.5);
}

TEST_CASE("bands as separate lines: a line 0.1 mm ahead sees the ground 20 rows earlier, lateral colour scales columns",
          "[sensor]") {
  const auto fp = camera::FocalPlane::from_json(
      json::parse(R"({"type": "pushbroom", "focal_length_mm": 100, "line_period_ms": 1,
                      "arrays": [{"detectors": 1000, "pitch_um": 10, "band": "red"},
                                 {"detectors": 1000, "pitch_um": 10, "band": "nir", "centre_mm": [0, 0.1],
                                  "lateral_colour": 2e-4}]})"), "bands.json");
  CHECK(fp.bands() == std::vector<std::string>{"nir", "red"});
  CHECK_THROWS_WITH(fp.band("", "views.jsonl:1"), Catch::Contains("several bands"));
  CHECK_THROWS_WITH(fp.band("blue", "views.jsonl:1"), Catch::Contains("no band 'blue'"));
  const sensor::PlatformSensor red(fp.band("red", "v"), flight(), Rigid3{}, 800, -0.4);
  const sensor::PlatformSensor nir(fp.band("nir", "v"), flight(), Rigid3{}, 800, -0.4);
  const Eigen::Vector3d x(-3.5, -190, 0);  // 350 px left of the track: columns 850
  const auto a = red.project(x), b = nir.project(x);
  REQUIRE(a);
  REQUIRE(b);
  // 0.1 mm ahead is 1 mrad (1.0002 with the band's lateral colour): 1 m ahead on the ground from 1000 m, flown
  // over in 20 ms, 20 lines of 1 ms sooner.
  CHECK(b->y() - a->y() == Approx(-20 * (1 + 2e-4)).margin(1e-6));
  // Lateral colour: the nir image is 2e-4 larger about the principal point: 350 px out, 0.07 px farther.
  CHECK(b->x() - a->x() == Approx(-(a->x() - 500) * 2e-4 / (1 + 2e-4)).margin(1e-6));
}

TEST_CASE("GDAL's RPC transformer on a simulated satellite image agrees with the exact model within the fit's error",
          "[sensor][rpc][gdal]") {
  const auto frame = geo::Frame::enu({29.97917, 31.13417, 60});
  const auto fp = camera::FocalPlane::from_json(
      json::parse(R"({"type": "pushbroom", "focal_length_mm": 18000, "line_period_ms": 0.074,
                      "arrays": [{"detectors": 600, "pitch_um": 13}]})"), "pleiades.json");
  const auto orbit = platform::platform_from_json(
      json::parse(R"({"type": "orbit", "altitude_m": 694000, "inclination_deg": 98.2, "pointing": {"pitch_deg": -10}})"),
      "orbit.json", frame);
  const Rigid3 to_scene = *geo::rigid_between(geo::Frame::ecef(), frame);
  const auto t = sensor::time_seeing(fp, *orbit.nominal, to_scene, Eigen::Vector3d::Zero(), -120, 120);
  REQUIRE(t);
  const sensor::PlatformSensor s(fp, orbit.nominal, to_scene, 500, *t - 0.0185);
  sensor::RpcFitOptions options;
  options.min_height_m = 40;
  options.max_height_m = 250;
  const auto fit = sensor::fit_rpc(s, frame, options);
  const auto dir = scratch_dir("pushbroom_gdal_rpc");
  const std::string path = (dir / "simulated.tif").string();
  geo::write_rpc_tiff(path, Image<float>(s.width(), s.height(), 1, 0.f), fit.rpc, -9999);
  for (const Eigen::Vector2d& pixel : {Eigen::Vector2d(20.5, 30.5), Eigen::Vector2d(300.5, 250.5), Eigen::Vector2d(577.2, 480.9)})
    for (const double h : {60.0, 200.0}) {
      const auto ray = s.ray(pixel);
      const auto x = sensor::point_at_height(*ray, frame, h);
      REQUIRE(x);
      const auto g = frame.geodetic_from_local(*x);
      char point[128];
      std::snprintf(point, sizeof point, "%.12f %.12f %.6f", g.lon_deg, g.lat_deg, g.h_m);
      const std::string command = "echo '" + std::string(point) + "' | gdaltransform -i -rpc '" + path + "' 2>/dev/null";
      FILE* pipe = popen(command.c_str(), "r");
      REQUIRE(pipe);
      double gx = 0, gy = 0;
      const int read = std::fscanf(pipe, "%lf %lf", &gx, &gy);
      pclose(pipe);
      REQUIRE(read == 2);
      INFO("pixel " << pixel.transpose() << " at " << h << " m: GDAL " << gx << " " << gy << "; fit check " << fit.check_max_px);
      CHECK((Eigen::Vector2d(gx, gy) - pixel).norm() < fit.check_max_px + 1e-3);
    }
}

TEST_CASE("a pixel's footprint on a plane: a pushbroom's from its rays, a pinhole's from its projection", "[sensor]") {
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ(), east = Eigen::Vector3d::UnitX(), north = Eigen::Vector3d::UnitY();
  // The straight flight above: a column is 0.1 m of ground toward the west, a line 0.05 m toward the north.
  const sensor::PlatformSensor s(line_sensor(), flight(), Rigid3{}, 800, -0.4);
  const Eigen::Vector3d x(3, -195, 0);
  const auto pixel = s.project(x);
  REQUIRE(pixel);
  const Eigen::Matrix2d footprint = s.footprint_on_plane(*pixel, x, up, east, north, 1000);
  Eigen::Matrix2d expected;
  expected << -0.1, 0, 0, 0.05;
  CHECK((footprint - expected).norm() < 1e-9);
  // The projection's Jacobian on the plane is its inverse.
  const Eigen::Matrix2d jacobian = sensor::projection_on_plane(s, x, *pixel, east, north, 1000);
  CHECK((jacobian * footprint - Eigen::Matrix2d::Identity()).norm() < 1e-6);
  // A pinhole (500 px focal) 100 m from the origin, 30 degrees above the plane: at the principal point a pixel
  // covers d² / (f² cos 60°) = 0.08 m², stretched 2 times along the line of sight's trace on the plane.
  const Eigen::Vector3d eye(0, -100 * std::cos(M_PI / 6), 100 * std::sin(M_PI / 6));
  const Eigen::Vector3d z = -eye.normalized(), right = z.cross(up).normalized(), down = z.cross(right);
  Eigen::Matrix3d r;
  r.row(0) = right, r.row(1) = down, r.row(2) = z;
  const sensor::CentralSensor pinhole(camera::Camera(camera::Model::SimplePinhole, 640, 480, {500, 320, 240}),
                                      Rigid3{Eigen::Quaterniond(r), -(r * eye)});
  const Eigen::Matrix2d f = pinhole.footprint_on_plane({320, 240}, Eigen::Vector3d::Zero(), up, east, north, 100);
  CHECK(std::abs(f.determinant()) == Approx(0.08).epsilon(2e-3));  // a forward difference of 0.5 px
  CHECK(f.col(0).norm() == Approx(0.2).epsilon(2e-3));  // across the line of sight: d / f
  CHECK(f.col(1).norm() == Approx(0.4).epsilon(2e-3));  // along it: d / (f sin 30°)
}
