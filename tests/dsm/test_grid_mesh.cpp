#include <catch2/catch.hpp>

#include <cmath>
#include <map>

#include "dsm/grid_mesh.hpp"
#include "dsm/holes.hpp"
#include "mesh/mesh.hpp"
#include "raycast/scene.hpp"

using namespace umbra;

namespace {

Image<float> grid_of(int w, int h, const std::function<float(int, int)>& height) {
  Image<float> im(w, h, 1);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) im.at(i, j) = height(i, j);
  return im;
}

// The grid mesh on the map: x east = column, y north = -row, so that "counter-clockwise from above" is the
// usual one.
mesh::TriangleMesh on_map(const dsm::GridMesh& g) {
  mesh::TriangleMesh m;
  for (const auto& p : g.points) m.vertices.emplace_back(p.x(), -p.y(), p.z());
  m.faces = g.faces;
  m.object_ids.assign(g.faces.size(), 0);
  m.source_faces = g.face_cells;
  return m;
}

// Every edge is used by at most two faces, in opposite directions (an oriented manifold with boundary).
void require_oriented_manifold(const mesh::TriangleMesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const auto& f : m.faces)
    for (int k = 0; k < 3; ++k) ++directed[{f[std::size_t(k)], f[std::size_t((k + 1) % 3)]}];
  for (const auto& [edge, count] : directed) {
    INFO("edge " << edge.first << " -> " << edge.second);
    REQUIRE(count == 1);
  }
}

double height_at(const raycast::Scene& scene, double x, double y) {
  const auto hit = scene.intersect({x, y, 1000}, {0, 0, -1});
  return hit ? 1000 - hit->distance : NAN;
}

}  // namespace

TEST_CASE("DSM grid: a plane becomes four faces per cell, all facing up, no walls", "[dsm]") {
  const auto heights = grid_of(5, 4, [](int i, int j) { return float(10 + 0.5 * i - 0.25 * j); });
  const auto g = dsm::triangulate_grid(heights, 2.0);
  CHECK(g.faces.size() == 4 * 20);
  CHECK(g.walls == 0);
  CHECK(g.points.size() == 20 + 6 * 5);  // centres and corners
  const auto m = on_map(g);
  require_oriented_manifold(m);
  for (std::size_t f = 0; f < m.num_faces(); ++f) REQUIRE(m.face_normal(f).z() > 0.5);
  // Border corners are fixed, inner ones free.
  std::size_t fixed = 0;
  for (const bool b : g.fixed) fixed += b;
  CHECK(fixed == 2 * (5 + 4));
  // A plane is reproduced everywhere but in the outer half cells (a border corner is the mean of the cells it touches).
  const raycast::Scene scene(m);
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{{0.5, -0.5}, {2.3, -1.7}, {3.6, -2.4}, {1.0, -2.0}})
    CHECK(height_at(scene, x, y) == Approx(10 + 0.5 * (x - 0.5) + 0.25 * (y + 0.5)).margin(1e-4));
}

TEST_CASE("DSM grid: a step higher than the wall step gets a vertical wall; cell centres keep their heights", "[dsm]") {
  const auto heights = grid_of(6, 4, [](int i, int) { return i < 3 ? 10.f : 20.f; });
  const auto g = dsm::triangulate_grid(heights, 1.0);
  CHECK(g.walls == 4);
  CHECK(g.wall_faces == 8);
  const auto m = on_map(g);
  require_oriented_manifold(m);
  double wall_area = 0;
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    const auto n = m.face_normal(f);
    if (std::abs(n.z()) < 1e-9) {
      CHECK(n.x() == Approx(-1));  // facing the low side (west)
      wall_area += m.face_area(f);
      for (const auto v : m.faces[f]) CHECK(m.vertices[v].x() == 3.0);
    } else {
      CHECK(n.z() == Approx(1));  // flat tops: each side keeps its own corners
    }
  }
  CHECK(wall_area == Approx(4 * 10));
  const raycast::Scene scene(m);
  CHECK(height_at(scene, 2.9, -2) == Approx(10).margin(1e-4));
  CHECK(height_at(scene, 3.1, -2) == Approx(20).margin(1e-4));

  // The same step under a larger wall step is a slope of one cell between the sides.
  const auto smooth = dsm::triangulate_grid(heights, 15.0);
  CHECK(smooth.walls == 0);
  const raycast::Scene smooth_scene(on_map(smooth));
  CHECK(height_at(smooth_scene, 3.0, -2) == Approx(15).margin(1e-4));
  CHECK(height_at(smooth_scene, 2.5, -1.5) == Approx(10).margin(1e-4));
}

TEST_CASE("DSM grid: blocks of random heights stay an oriented manifold and reproduce every sample", "[dsm]") {
  std::uint32_t state = 7;
  auto next = [&] { return (state = state * 1664525u + 1013904223u) >> 8; };
  for (const double step : {0.0, 1.5, 1e9}) {
    const auto heights = grid_of(12, 9, [&](int, int) {
      const auto r = next() % 10;
      return r == 0 ? NAN : float(r % 4) * 2.f + float(next() % 100) * 0.01f;
    });
    const auto g = dsm::triangulate_grid(heights, step);
    const auto m = on_map(g);
    INFO("wall step " << step);
    require_oriented_manifold(m);
    const raycast::Scene scene(m);
    for (int j = 0; j < heights.height; ++j)
      for (int i = 0; i < heights.width; ++i) {
        const double z = height_at(scene, i + 0.5, -(j + 0.5));
        if (std::isnan(heights.at(i, j))) {
          // No face over a nodata cell's centre.
          CHECK(std::isnan(z));
        } else {
          REQUIRE(z == Approx(heights.at(i, j)).margin(1e-4));
        }
      }
  }
}

TEST_CASE("DSM holes: found with their sizes, filled exactly where the surface is a plane", "[dsm]") {
  auto heights = grid_of(10, 8, [](int i, int j) { return float(5 + 0.3 * i + 0.7 * j); });
  const auto plane = heights;
  for (const auto& [i, j] : std::vector<std::pair<int, int>>{{4, 3}, {5, 3}, {4, 4}, {5, 4}, {5, 5}, {0, 0}, {1, 0}, {9, 7}})
    heights.at(i, j) = NAN;
  auto holes = dsm::find_holes(heights);
  REQUIRE(holes.size() == 3);
  CHECK(holes[0].cells.size() == 5);
  CHECK_FALSE(holes[0].touches_border);
  CHECK(holes[1].cells.size() == 2);
  CHECK(holes[1].touches_border);
  CHECK(holes[2].cells.size() == 1);
  // Fill only holes of up to 2 cells: the inner one stays open.
  auto partly = heights;
  auto partly_holes = holes;
  dsm::fill_holes(partly, partly_holes, 2);
  CHECK(std::isnan(partly.at(4, 3)));
  CHECK(std::isfinite(partly.at(0, 0)));
  dsm::fill_holes(heights, holes, 0);
  // A plane is harmonic: the inner hole comes back exactly; at the border the mirror bends it a little.
  for (const auto& [i, j] : std::vector<std::pair<int, int>>{{4, 3}, {5, 3}, {4, 4}, {5, 4}, {5, 5}})
    CHECK(heights.at(i, j) == Approx(plane.at(i, j)).margin(1e-4));
  CHECK(heights.at(0, 0) == Approx(plane.at(0, 0)).margin(1.0));
  const auto report = dsm::holes_report(holes, 4.0);
  CHECK(report["holes"] == 3);
  CHECK(report["filled_cells"] == 8);
  CHECK(report["largest"][0]["area_m2"] == 20.0);

  Image<float> empty(3, 3, 1, NAN);
  auto all = dsm::find_holes(empty);
  CHECK_THROWS_WITH(dsm::fill_holes(empty, all, 0), Catch::Contains("no cell has a height"));
}
