#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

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
  CHECK_THROWS_WITH(geo::Frame::from_json({{"type", "mercator"}}, "f.json"), Catch::Contains("type"));
  CHECK_THROWS_WITH(geo::Frame::from_json({{"type", "utm"}}, "f.json"), Catch::Contains("zone"));
  CHECK_THROWS_WITH(geo::Frame::from_json({{"type", "utm"}, {"zone", 36}, {"hemisphere", "up"}}, "f.json"),
                    Catch::Contains("hemisphere"));
  const auto utm = geo::Frame::from_json({{"type", "utm"}, {"zone", 36}, {"hemisphere", "north"}}, "f.json");
  CHECK(utm.kind() == geo::Frame::Kind::Utm);
  CHECK(geo::Frame::from_json(utm.to_json(), "f.json").utm_zone() == 36);
  CHECK(geo::Frame::from_json({{"type", "ecef"}}, "f.json").kind() == geo::Frame::Kind::Ecef);
  CHECK_THROWS_WITH(local.ecef_from_local({0, 0, 0}), Catch::Contains("not georeferenced"));
  // Valid JSON followed by anything else is not a frame file.
  const auto dir = std::filesystem::temp_directory_path() / "umbra-frame-files";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "trailing.json") << R"({"type": "ecef"} {"type": "utm"})";
  CHECK_THROWS_WITH(geo::Frame::read((dir / "trailing.json").string()),
                    Catch::Contains("trailing.json") && Catch::Contains("not valid JSON"));
}


TEST_CASE("conversions between ENU, UTM and ECEF frames, rigid motions where they exist", "[geo]") {
  const auto enu = geo::Frame::enu({29.97917, 31.13417, 75});
  const auto other = geo::Frame::enu({29.98, 31.14, 20});
  const auto utm = geo::Frame::utm(36, true);
  const auto ecef = geo::Frame::ecef();
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(115.15, -115.15, 138.5), Eigen::Vector3d(-350, 350, -2)}) {
    // ENU -> UTM -> ENU and ENU -> ECEF -> other ENU -> ENU are exact to rounding.
    CHECK((geo::convert(utm, enu, geo::convert(enu, utm, x)) - x).norm() < 1e-6);
    CHECK((geo::convert(other, enu, geo::convert(ecef, other, geo::convert(enu, ecef, x))) - x).norm() < 1e-6);
    // Heights in a UTM frame are ellipsoidal heights.
    CHECK(geo::convert(enu, utm, x).z() == Approx(enu.geodetic_from_local(x).h_m).margin(1e-9));
  }
  // The apex of the Great Pyramid in UTM zone 36N as PROJ gives it (gdaltransform -s_srs EPSG:4326
  // -t_srs EPSG:32636): an independent implementation agrees to well under a millimetre.
  const Eigen::Vector3d apex = geo::convert(enu, utm, {0, 0, 0});
  CHECK(apex.x() == Approx(319991.398102721).margin(1e-4));
  CHECK(apex.y() == Approx(3317942.11724948).margin(1e-4));
  const auto motion = geo::rigid_between(enu, other);
  REQUIRE(motion);
  const Eigen::Vector3d x(100, -40, 55);
  CHECK(((*motion) * x - geo::convert(enu, other, x)).norm() < 1e-6);
  CHECK_FALSE(geo::rigid_between(enu, utm));
  CHECK_FALSE(geo::rigid_between(enu, geo::Frame::local({0, 0, 1})));
}

#include "geo/up_estimate.hpp"

TEST_CASE("up from level cameras and from the ground", "[geo]") {
  using Eigen::Vector3d;
  const Vector3d up = Vector3d(0.1, -0.2, 1).normalized();
  // Level cameras (no roll, no pitch) looking in several horizontal directions about `up`.
  const Vector3d east = up.cross(Vector3d::UnitX()).normalized(), north = up.cross(east);
  std::vector<umbra::Rigid3> cameras;
  for (int k = 0; k < 5; ++k) {
    const double yaw = 1.3 * k;
    const Vector3d z = std::cos(yaw) * east + std::sin(yaw) * north;  // forward, horizontal
    const Vector3d y = -up, x = y.cross(z);                           // image down is world down
    Eigen::Matrix3d r;
    r << x.transpose(), y.transpose(), z.transpose();
    cameras.push_back({Eigen::Quaterniond(r), Vector3d(k, 0, 0)});
  }
  const auto from_cameras = umbra::geo::up_from_cameras(cameras);
  CHECK((from_cameras.up - up).norm() < 1e-12);
  CHECK(from_cameras.spread_deg < 1e-6);
  // A ground plane perpendicular to `up` with a box on it, the first estimate 10 degrees off.
  umbra::mesh::TriangleMesh m;
  m.vertices = {-50 * east - 50 * north, 50 * east - 50 * north, 50 * east + 50 * north, -50 * east + 50 * north,
                5 * up, 5 * up + 3 * east, 5 * up + 3 * north, 3 * east};
  m.faces = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 5, 7}};  // ground, the box's top, one of its walls
  m.object_ids.assign(4, 0);
  m.source_faces = {0, 1, 2, 3};
  const Vector3d tilted = (up + 0.17 * east).normalized();
  const auto from_ground = umbra::geo::up_from_ground(m, tilted);
  CHECK((from_ground.up - up).norm() < 1e-9);
  CHECK(from_ground.area_fraction > 0.99);
  CHECK_THROWS(umbra::geo::up_from_cameras({}));
  CHECK_THROWS_WITH(umbra::geo::up_from_ground(m, east), Catch::Contains("no face"));
}

TEST_CASE("up from plumb walls does not follow a sloping ground", "[geo]") {
  using Eigen::Vector3d;
  const Vector3d up = Vector3d(0.1, -0.2, 1).normalized();
  const Vector3d east = up.cross(Vector3d::UnitX()).normalized(), north = up.cross(east);
  // Two walls at right angles (a facade and a pavilion's side) on a ground that slopes 8 degrees: the ground's
  // normal is 8 degrees off, the walls' common direction is up.
  const Vector3d slope_up = (up + std::tan(8 * M_PI / 180) * north).normalized();
  umbra::mesh::TriangleMesh m;
  auto quad = [&](const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& d) {
    const auto base = std::uint32_t(m.vertices.size());
    m.vertices.insert(m.vertices.end(), {a, b, c, d});
    m.faces.push_back({base, base + 1, base + 2});
    m.faces.push_back({base, base + 2, base + 3});
  };
  const Vector3d across = slope_up.cross(east).normalized();  // in the sloping ground, perpendicular to east
  quad(-20 * east - 20 * across, 20 * east - 20 * across, 20 * east + 20 * across, -20 * east + 20 * across);
  quad(-10 * east, 10 * east, 10 * east + 8 * up, -10 * east + 8 * up);               // facade, facing north
  quad(10 * east, 10 * east - 6 * north, 10 * east - 6 * north + 8 * up, 10 * east + 8 * up);  // side, facing east
  m.object_ids.assign(m.faces.size(), 0);
  m.source_faces.resize(m.faces.size());
  for (std::size_t i = 0; i < m.faces.size(); ++i) m.source_faces[i] = std::uint32_t(i);
  const auto ground = umbra::geo::up_from_ground(m, up);
  CHECK(std::acos(ground.up.dot(up)) * 180 / M_PI > 7.9);
  const auto walls = umbra::geo::up_from_walls(m, ground.up);
  CHECK((walls.up - up).norm() < 1e-9);
  CHECK(walls.rms_deg < 1e-6);
  CHECK(walls.second_spread > 0.1);
  umbra::mesh::TriangleMesh flat = m;  // the ground alone has no walls
  flat.faces.resize(2);
  flat.object_ids.resize(2);
  flat.source_faces.resize(2);
  CHECK_THROWS_WITH(umbra::geo::up_from_walls(flat, up), Catch::Contains("no face"));
}
