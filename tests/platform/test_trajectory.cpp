#include <GeographicLib/Constants.hpp>
#include <catch2/catch.hpp>
#include <cmath>

#include "core/error.hpp"
#include "geo/frame.hpp"
#include "platform/platform_errors.hpp"
#include "platform/platform_file.hpp"
#include "platform/trajectory.hpp"
#include "sun/sun.hpp"

using namespace umbra;
using nlohmann::json;

TEST_CASE("flight line: constant velocity along the heading, body x forward and z down", "[platform]") {
  const auto file = platform::platform_from_json(
      json::parse(R"({"type": "flight_line", "start": [10, -500, 800], "heading_deg": 90, "speed_m_s": 50})"),
      "flight.json", geo::Frame::local({0, 0, 1}));
  const auto p = file.nominal->pose(2);
  REQUIRE(p);
  CHECK((p->position - Eigen::Vector3d(110, -500, 800)).norm() < 1e-12);  // heading 90: toward +x (east)
  CHECK((p->world_from_body * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX()).norm() < 1e-12);
  CHECK((p->world_from_body * Eigen::Vector3d::UnitZ() + Eigen::Vector3d::UnitZ()).norm() < 1e-12);
  CHECK((p->world_from_body * Eigen::Vector3d::UnitY() + Eigen::Vector3d::UnitY()).norm() < 1e-12);  // right of east: south
}

TEST_CASE("pointing: pitch > 0 looks forward, roll > 0 looks left", "[platform]") {
  const auto pitched = platform::platform_from_json(
      json::parse(R"({"type": "flight_line", "start": [0, 0, 1000], "heading_deg": 0, "speed_m_s": 50,
                      "pointing": {"pitch_deg": 20}})"), "f.json", std::nullopt);
  const Eigen::Vector3d look = pitched.nominal->pose(0)->world_from_body * Eigen::Vector3d::UnitZ();
  CHECK(look.y() == Approx(std::sin(20 * M_PI / 180)));  // heading 0: forward is +y
  const auto rolled = platform::platform_from_json(
      json::parse(R"({"type": "flight_line", "start": [0, 0, 1000], "heading_deg": 0, "speed_m_s": 50,
                      "pointing": {"roll_deg": 10}})"), "f.json", std::nullopt);
  const Eigen::Vector3d look2 = rolled.nominal->pose(0)->world_from_body * Eigen::Vector3d::UnitZ();
  CHECK(look2.x() == Approx(-std::sin(10 * M_PI / 180)));  // left of north: west
}

TEST_CASE("circular orbit: over its point at t = 0, Kepler's period, the inclination, southbound when descending",
          "[platform]") {
  platform::OrbitSpec spec;
  spec.over_lat_deg = 29.97917;
  spec.over_lon_deg = 31.13417;
  spec.altitude_m = 694000;
  spec.inclination_deg = 98.2;
  const platform::CircularOrbit orbit(spec);
  const auto p0 = orbit.pose(0);
  REQUIRE(p0);
  const auto g = geo::geodetic_from_ecef(p0->position);
  CHECK(g.lat_deg == Approx(spec.over_lat_deg).margin(1e-9));
  CHECK(g.lon_deg == Approx(spec.over_lon_deg).margin(1e-9));
  CHECK(g.h_m == Approx(694000).margin(1e-3));
  const double r = p0->position.norm();
  CHECK(orbit.period_s() == Approx(2 * M_PI * std::sqrt(r * r * r / GeographicLib::Constants::WGS84_GM())));
  CHECK(orbit.period_s() == Approx(5900).margin(100));  // a 694 km orbit: about 98.5 minutes
  // Angular momentum in inertial axes (those of ECEF at t = 0): undo the Earth's turn at t.
  const double dt = 1, w = GeographicLib::Constants::WGS84_omega();
  const Eigen::Vector3d a = p0->position;
  const Eigen::Vector3d b = Eigen::AngleAxisd(w * dt, Eigen::Vector3d::UnitZ()) * orbit.pose(dt)->position;
  CHECK(a.cross(b).normalized().z() == Approx(std::cos(98.2 * M_PI / 180)).margin(1e-9));
  CHECK(geo::geodetic_from_ecef(orbit.pose(10)->position).lat_deg < spec.over_lat_deg);
  // Yaw steering: body x along the velocity over the ground; z toward the geocentre.
  const Eigen::Vector3d x = p0->world_from_body * Eigen::Vector3d::UnitX();
  CHECK(x.dot(orbit.ground_velocity(0).normalized()) > 0.9999);
  CHECK((p0->world_from_body * Eigen::Vector3d::UnitZ()).dot(-a.normalized()) > 1 - 1e-9);
  spec.inclination_deg = 20;
  CHECK_THROWS_WITH(platform::CircularOrbit(spec), Catch::Contains("never reaches latitude"));
}

TEST_CASE("samples: Lagrange positions reproduce a cubic, slerp attitudes, no extrapolation", "[platform]") {
  std::vector<platform::TrajectorySample> samples;
  auto cubic = [](double t) { return Eigen::Vector3d(1 + 2 * t - t * t + 0.5 * t * t * t, 3 * t, -t * t); };
  const Eigen::Quaterniond q0 = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond q1(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()));
  for (int i = 0; i <= 10; ++i) samples.push_back({0.5 * i, cubic(0.5 * i), q0.slerp(i / 10.0, q1)});
  const platform::SampledTrajectory trajectory(samples, platform::Coordinates::Scene, 8, "eph.json");
  for (const double t : {0.0, 0.13, 2.2, 4.97, 5.0}) {
    const auto p = trajectory.pose(t);
    REQUIRE(p);
    CHECK((p->position - cubic(t)).norm() < 1e-9);
    CHECK(p->world_from_body.angularDistance(q0.slerp(t / 5, q1)) < 1e-9);
  }
  CHECK_FALSE(trajectory.pose(-0.01));
  CHECK_FALSE(trajectory.pose(5.01));
  auto bad = samples;
  bad[3].t = bad[2].t;
  CHECK_THROWS_WITH(platform::SampledTrajectory(bad, platform::Coordinates::Scene, 8, "eph.json"),
                    Catch::Contains("eph.json: sample 4: times must increase"));
  bad = samples;
  bad[5].world_from_body.coeffs() *= 1.01;
  CHECK_THROWS_WITH(platform::SampledTrajectory(bad, platform::Coordinates::Scene, 8, "eph.json"),
                    Catch::Contains("sample 6: attitude: expected a unit quaternion"));
}

TEST_CASE("errors: a sinusoid is exact, a random walk has the stated spread and comes back from its seed",
          "[platform]") {
  platform::PlatformErrors errors;
  errors.roll.sinusoids = {{40, 25, 30}};
  errors.pitch.random_walk = 10;
  errors.seed = 11;
  auto nominal = std::make_shared<platform::FlightLine>(Eigen::Vector3d(0, 0, 1000), Eigen::Vector3d(0, 50, 0),
                                                        Eigen::Vector3d::UnitZ(), platform::Pointing{});
  const platform::PerturbedTrajectory a(nominal, errors, 0, 2), b(nominal, errors, 0, 2);
  for (const double t : {0.0, 0.0137, 0.5, 1.9}) {
    CHECK(a.angles_rad(t).x() == Approx(40e-6 * std::sin(2 * M_PI * 25 * t + M_PI / 6)).margin(1e-15));
    CHECK(a.angles_rad(t).y() == b.angles_rad(t).y());
  }
  // The attitude error turns the body: the boresight moves by the roll angle.
  const double t = 0.01;
  const Eigen::Vector3d nominal_look = nominal->pose(t)->world_from_body * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d look = a.pose(t)->world_from_body * Eigen::Vector3d::UnitZ();
  CHECK(std::acos(std::min(1.0, nominal_look.dot(look))) ==
        Approx(std::hypot(a.angles_rad(t).x(), a.angles_rad(t).y())).epsilon(1e-6));
  // Spread of the walk after 1 s over many seeds: 10 µrad (standard error of the estimate about 1.6 %).
  double sum2 = 0;
  const int seeds = 2000;
  for (int s = 0; s < seeds; ++s) {
    platform::ErrorSignal walk;
    walk.random_walk = 10;
    const platform::ErrorRealisation r(walk, std::uint64_t(s), 0, 1, 1e-3);
    sum2 += r.at(1) * r.at(1);
  }
  CHECK(std::sqrt(sum2 / seeds) == Approx(10).epsilon(0.06));
  platform::PlatformErrors other = errors;
  other.seed = 12;
  const platform::PerturbedTrajectory c(nominal, other, 0, 2);
  CHECK(c.angles_rad(1).y() != a.angles_rad(1).y());
}

TEST_CASE("platform files: each mistake names the file and the field", "[platform]") {
  auto error_of = [](const char* text) {
    try {
      platform::platform_from_json(json::parse(text), "p.json", std::nullopt);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(error_of(R"({"type": "flight_line", "start": [0, 0, 1], "heading_deg": 0, "speed_m_s": -3})"),
             Catch::Contains("p.json") && Catch::Contains("speed_m_s: expected a number in"));
  CHECK_THAT(error_of(R"({"type": "glider"})"), Catch::Contains("type: expected"));
  CHECK_THAT(error_of(R"({"type": "orbit", "altitude_m": 700000, "inclination_deg": 98})"),
             Catch::Contains("over: missing"));
  CHECK_THAT(error_of(R"({"type": "samples", "samples": [{"t": 0, "position": [0, 0, 0], "attitude": [1, 0, 0, 0]},
                                                         {"t": 0, "position": [1, 0, 0], "attitude": [1, 0, 0, 0]}]})"),
             Catch::Contains("times must increase"));
  CHECK_THAT(error_of(R"({"type": "flight_line", "start": [0, 0, 1], "heading_deg": 0, "speed_m_s": 3,
                          "errors": {"roll": {"sinusoids": [{"amplitude_urad": 1, "frequency_hz": -2}]}}})"),
             Catch::Contains("errors.roll.sinusoids[0].frequency_hz"));
}

TEST_CASE("orbit from the local time of its node: the node is crossed at that solar time", "[platform][sun]") {
  platform::OrbitSpec spec;
  spec.over_lat_deg = 29.97917;
  spec.over_lon_deg = 31.13417;
  spec.altitude_m = 694000;
  spec.inclination_deg = 98.2;
  spec.local_time_of_node_h = 10.5;
  spec.epoch_utc = "2013-02-08T08:36:00Z";
  const platform::CircularOrbit orbit(spec);
  const auto p0 = orbit.pose(0)->position;
  CHECK(std::asin(p0.normalized().z()) * 180 / M_PI ==
        Approx(std::asin(geo::ecef_from_geodetic({spec.over_lat_deg, spec.over_lon_deg, 694000}).normalized().z()) * 180 /
               M_PI).margin(1e-9));
  // Southbound to the equator: find the crossing, then the local solar time below the satellite there.
  double lo = 0, hi = 1500;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (orbit.pose(mid)->position.z() > 0 ? lo : hi) = mid;
  }
  const Eigen::Vector3d node = orbit.pose(lo)->position;
  CHECK(std::abs(node.z()) < 1e-3);
  const Eigen::Vector3d sun = sun::geocentric_sun(sun::parse_time(spec.epoch_utc), lo).toward_ecef;
  const double hours = std::remainder(std::atan2(node.y(), node.x()) - std::atan2(sun.y(), sun.x()), 2 * M_PI) * 12 / M_PI + 12;
  CHECK(hours == Approx(10.5).margin(1e-6));
  CHECK(orbit.cross_track_m() > 0);
  CHECK(std::isfinite(orbit.cross_track_m()));
  INFO("cross-track distance from Giza: " << orbit.cross_track_m() << " m");
  CHECK_THROWS_WITH(platform::platform_from_json(json::parse(R"({"type": "orbit", "altitude_m": 694000,
                        "inclination_deg": 98.2, "over": {"lat": 30, "lon": 31}, "local_time_of_node_h": 10.5})"),
                                                 "o.json", std::nullopt),
                    Catch::Contains("epoch_utc: missing"));
}
