#include <catch2/catch.hpp>
#include <cmath>
#include <map>

#include "core/error.hpp"
#include "mesh/shapes.hpp"

using namespace umbra;

namespace {

double area_of(const mesh::TriangleMesh& m, std::uint32_t object) {
  double total = 0;
  for (std::size_t f = 0; f < m.num_faces(); ++f)
    if (m.object_ids[f] == object) total += m.face_area(f);
  return total;
}

// Every edge of the pyramid's faces is shared by two of them, except the base's four: a closed shell on the ground.
std::size_t open_edges(const mesh::TriangleMesh& m, std::uint32_t object) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> count;
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    if (m.object_ids[f] != object) continue;
    for (int k = 0; k < 3; ++k) {
      auto a = m.faces[f][k], b = m.faces[f][(k + 1) % 3];
      ++count[{std::min(a, b), std::max(a, b)}];
    }
  }
  std::size_t open = 0;
  for (const auto& [edge, n] : count) open += n == 1;
  return open;
}

}  // namespace

TEST_CASE("pointed pyramid: face slopes and areas from its side and height", "[mesh][shapes]") {
  const double side = 230.3, height = 146.6;
  const auto p = mesh::make_pyramid({side, height, 0, 0, 700, 8});
  CHECK(p.top_side == 0);
  CHECK(p.mesh.num_faces() == 2 * 8 * 8 + 4);
  CHECK(area_of(p.mesh, 0) == Approx(700.0 * 700.0));
  const double slant = std::hypot(side / 2, height);
  CHECK(area_of(p.mesh, 1) == Approx(4 * 0.5 * side * slant));
  CHECK(open_edges(p.mesh, 1) == 4);
  const double slope = std::atan2(height, side / 2);
  for (std::size_t f = 0; f < p.mesh.num_faces(); ++f) {
    const auto n = p.mesh.face_normal(f);
    if (p.mesh.object_ids[f] == 0) CHECK(n.z() == Approx(1.0));
    else CHECK(std::acos(n.z()) == Approx(slope));
  }
}

TEST_CASE("frustum: the slope sets the platform, azimuth turns the faces clockwise", "[mesh][shapes]") {
  const double side = 230.3, height = 138.5, slope_deg = 51.84, azimuth = 10;
  const auto p = mesh::make_pyramid({side, height, slope_deg, azimuth, 0, 8});
  const double expected_top = side - 2 * height / std::tan(slope_deg * M_PI / 180);
  CHECK(p.top_side == Approx(expected_top));
  CHECK(p.mesh.num_faces() == 10);
  CHECK(open_edges(p.mesh, 1) == 4);
  // The south face's outward normal points to azimuth 180 + 10 degrees (clockwise from north).
  bool found = false;
  for (std::size_t f = 0; f < p.mesh.num_faces(); ++f) {
    const auto n = p.mesh.face_normal(f);
    if (n.z() > 0.99) continue;
    CHECK(std::acos(n.z()) * 180 / M_PI == Approx(slope_deg).margin(1e-9));
    const double azimuth_deg = std::atan2(n.x(), n.y()) * 180 / M_PI;
    if (std::abs(azimuth_deg - (-170)) < 1e-6) found = true;
  }
  CHECK(found);
}

TEST_CASE("pyramid figures that cannot be built are refused", "[mesh][shapes]") {
  CHECK_THROWS_WITH(mesh::make_pyramid({230, 138, 30, 0, 0, 8}), Catch::Contains("too shallow"));
  CHECK_THROWS_WITH(mesh::make_pyramid({230, 138, 0, 0, 200, 8}), Catch::Contains("larger than the base"));
  CHECK_THROWS_WITH(mesh::make_pyramid({-1, 138, 0, 0, 0, 8}), Catch::Contains("side"));
  CHECK_THROWS_WITH(mesh::make_pyramid({230, NAN, 0, 0, 0, 8}), Catch::Contains("height"));
  CHECK_THROWS_AS(mesh::make_pyramid({230, 138, 95, 0, 0, 8}), Error);
}
