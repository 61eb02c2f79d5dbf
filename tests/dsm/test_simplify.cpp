#include <catch2/catch.hpp>

#include <cmath>

#include "dsm/grid_mesh.hpp"
#include "dsm/simplify.hpp"

using namespace umbra;

namespace {

// The height of the simplified surface over (x, y), exactly (barycentric in double), NaN where no face is.
double surface_height(const std::vector<Eigen::Vector3d>& p, const std::vector<std::array<std::uint32_t, 3>>& faces,
                      double x, double y) {
  double best = NAN;
  for (const auto& f : faces) {
    const Eigen::Vector3d &a = p[f[0]], &b = p[f[1]], &c = p[f[2]];
    const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (std::abs(area) < 1e-12) continue;
    const double wa = ((b.x() - x) * (c.y() - y) - (b.y() - y) * (c.x() - x)) / area;
    const double wb = ((x - a.x()) * (c.y() - a.y()) - (y - a.y()) * (c.x() - a.x())) / area;
    const double wc = 1 - wa - wb;
    if (wa < -1e-9 || wb < -1e-9 || wc < -1e-9) continue;
    const double z = wa * a.z() + wb * b.z() + wc * c.z();
    if (!(z <= best)) best = std::isnan(best) ? z : std::max(best, z);
  }
  return best;
}

}  // namespace

TEST_CASE("simplified height field: every vertex within the bound, walls and border kept", "[dsm]") {
  // A pyramid with a terrace and a tower on a slope: ridges, a wall, flat parts.
  const int w = 40, h = 36;
  Image<float> heights(w, h, 1);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const double pyramid = std::max(0.0, 12 - 0.8 * std::max(std::abs(i - 14.5), std::abs(j - 17.5)));
      const double tower = (i >= 28 && i < 34 && j >= 10 && j < 18) ? 9 : 0;
      heights.at(i, j) = float(100 + 0.05 * j + pyramid + tower + 0.01 * std::sin(1.7 * i + 0.3 * j));
    }
  const auto grid_mesh = dsm::triangulate_grid(heights, 2.0);
  REQUIRE(grid_mesh.walls > 0);
  // Metres with z up: x east = column, y north = -row.
  std::vector<Eigen::Vector3d> points;
  for (const auto& p : grid_mesh.points) points.emplace_back(p.x(), -p.y(), p.z());
  std::size_t whole_faces = 0;
  // Whole, and in tiles of 16 cells (3 x 3, the tower across a seam), then the seams.
  for (const auto& [bound, tile] : {std::pair{0.05, 0}, std::pair{0.3, 0}, std::pair{0.3, 16}}) {
    dsm::SimplifyReport report;
    const auto tiles = tile > 0 ? dsm::tiles_of_grid(grid_mesh.face_cells, w, tile) : std::vector<std::uint32_t>{};
    const auto faces = dsm::simplify_heightfield(points, grid_mesh.faces, grid_mesh.fixed, bound, &report, tiles);
    INFO("bound " << bound << ", tile " << tile << ": " << report.to_json().dump());
    CHECK(report.faces_after < report.faces_before / 4);
    if (tile == 0) {
      whole_faces = report.faces_after;
      CHECK(report.tiles == 1);
    } else {
      CHECK(report.tiles == 9);
      // The seams, held in the tiles, simplify afterwards: about as few faces as in one piece.
      CHECK(report.faces_after < report.faces_after_tiles);
      CHECK(double(report.faces_after) < 1.25 * double(whole_faces));
    }
    double worst = 0;
    for (std::size_t v = 0; v < points.size(); ++v) {
      if (grid_mesh.fixed[v]) continue;  // on a wall: two heights over one place
      const double z = surface_height(points, faces, points[v].x(), points[v].y());
      REQUIRE(std::isfinite(z));
      worst = std::max(worst, std::abs(z - points[v].z()));
    }
    CHECK(worst <= bound + 1e-9);
    // Every fixed vertex is still used.
    std::vector<bool> used(points.size(), false);
    for (const auto& f : faces)
      for (const auto v : f) used[v] = true;
    for (std::size_t v = 0; v < points.size(); ++v)
      if (grid_mesh.fixed[v]) REQUIRE(used[v]);
  }
}

TEST_CASE("simplification: tiles must be one per face, faces must name vertices", "[dsm]") {
  const std::vector<Eigen::Vector3d> points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::vector<std::array<std::uint32_t, 3>> faces = {{0, 1, 2}};
  const std::vector<bool> fixed(3, false);
  CHECK_THROWS_WITH(dsm::simplify_heightfield(points, faces, fixed, 0.1, nullptr, {0, 1}), Catch::Contains("one tile per face"));
  CHECK_THROWS_WITH(dsm::simplify_heightfield(points, {{0, 1, 3}}, fixed, 0.1), Catch::Contains("names no vertex"));
  CHECK_THROWS(dsm::tiles_of_grid({0}, 0, 16));
}
