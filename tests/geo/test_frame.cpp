#include <catch2/catch.hpp>

#include "core/error.hpp"
#include "geo/frame.hpp"

using namespace umbra;

TEST_CASE("ENU frame: geodetic <-> local <-> ECEF round trips", "[geo]") {
  const auto frame = geo::Frame::enu({29.97917, 31.13417, 60.0});
  const Eigen::Vector3d x(120.5, -80.25, 138.5);
  const auto g = frame.geodetic_from_local(x);
  CHECK((frame.local_from_geodetic(g) - x).norm() < 1e-6);
  CHECK((frame.local_from_ecef(frame.ecef_from_local(x)) - x).norm() < 1e-6);
  // Up is up: 100 m above the origin is 100 m higher on the ellipsoid.
  CHECK(frame.geodetic_from_local({0, 0, 100}).h_m == Approx(160.0).margin(1e-6));
  CHECK(frame.geodetic_from_local({0, 1000, 0}).lat_deg > 29.97917);
  CHECK(frame.geodetic_from_local({1000, 0, 0}).lon_deg > 31.13417);
}

TEST_CASE("frames at the poles and on the antimeridian are valid", "[geo]") {
  for (const geo::Geodetic& origin : {geo::Geodetic{90, 0, 0}, geo::Geodetic{-90, 45, 10}, geo::Geodetic{10, 180, 0}, geo::Geodetic{10, -180, 0}}) {
    const auto frame = geo::Frame::enu(origin);
    const Eigen::Vector3d x(500, 500, 20);
    CHECK((frame.local_from_geodetic(frame.geodetic_from_local(x)) - x).norm() < 1e-6);
  }
}

TEST_CASE("frame files: JSON round trip and clear errors", "[geo]") {
  const auto local = geo::Frame::local({0, -1, 0});
  const auto back = geo::Frame::from_json(local.to_json(), "f.json");
  CHECK(back.kind() == geo::Frame::Kind::Local);
  CHECK((back.up() - Eigen::Vector3d(0, -1, 0)).norm() < 1e-15);
  CHECK_THROWS_WITH(geo::Frame::from_json({{"type", "enu"}, {"origin", {{"lat", 95}, {"lon", 0}, {"h", 0}}}}, "f.json"),
                    Catch::Contains("f.json") && Catch::Contains("origin.lat"));
  CHECK_THROWS_WITH(geo::Frame::from_json({{"type", "utm"}}, "f.json"), Catch::Contains("type"));
  CHECK_THROWS_WITH(local.ecef_from_local({0, 0, 0}), Catch::Contains("not georeferenced"));
}

