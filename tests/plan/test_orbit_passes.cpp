#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "plan/orbit_passes.hpp"
#include "sensor/view_sensor.hpp"

using namespace umbra;

TEST_CASE("orbit passes: each pass looks sideways by its roll and has the target at its image centre", "[plan][sensor]") {
  const auto dir = std::filesystem::temp_directory_path() / "umbra-orbit-passes";
  std::filesystem::create_directories(dir);
  const std::string sensor_path = (dir / "line.json").string();
  std::ofstream(sensor_path) << R"({"type": "pushbroom", "focal_length_mm": 18000, "line_period_ms": 0.074,
                                    "arrays": [{"detectors": 800, "pitch_um": 13}]})";
  const auto platform = nlohmann::json::parse(R"({"type": "orbit", "altitude_m": 694000, "inclination_deg": 98.2,
                                                  "direction": "descending"})");
  const geo::Frame frame = geo::Frame::enu({29.98, 31.13, 75});
  const Eigen::Vector3d target(120, -40, 10);
  const auto views = plan::orbit_passes("p", sensor_path, platform, "orbit.json", 600, {-20, 0, 20}, target, frame);
  REQUIRE(views.size() == 3);
  CHECK(views[2].name == "p-pass-3");
  std::vector<double> incidence;
  for (const auto& v : views) {
    const auto s = sensor::make_sensor(v, frame);
    const auto p = s->project(target);
    REQUIRE(p);
    CHECK(p->x() == Approx(400).margin(0.5));
    CHECK(p->y() == Approx(300).margin(0.5));
    incidence.push_back(std::acos(-s->ray(*p)->direction.z()) * 180 / M_PI);
  }
  // On the sphere, a 20 degree look from 694 km meets the ground at asin((R + H) / R x sin 20) = 22.3 degrees.
  const double expected = std::asin((6371000.0 + 694000) / 6371000 * std::sin(20 * M_PI / 180)) * 180 / M_PI;
  CHECK(incidence[0] == Approx(expected).margin(0.3));
  CHECK(incidence[2] == Approx(expected).margin(0.3));
  CHECK(incidence[1] < 0.5);
  auto rolled = platform;
  rolled["pointing"]["roll_deg"] = 5;
  CHECK_THROWS_WITH(plan::orbit_passes("p", sensor_path, rolled, "orbit.json", 600, {0}, target, frame),
                    Catch::Contains("orbit.json: pointing.roll_deg is set"));
  CHECK_THROWS_AS(plan::orbit_passes("p", sensor_path, nlohmann::json::parse(R"({"type": "flight_line"})"), "f.json", 600,
                                     {0}, target, frame), Error);
}
