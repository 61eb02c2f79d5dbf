#include "dsm/holes.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.hpp"

namespace umbra::dsm {

namespace {

constexpr std::array<std::array<int, 2>, 4> kNeighbours{{{1, 0}, {-1, 0}, {0, 1}, {0, -1}}};

bool missing(const Image<float>& heights, int i, int j) { return !(heights.at(i, j) == heights.at(i, j)); }

}  // namespace

std::vector<Hole> find_holes(const Image<float>& heights) {
  const int w = heights.width, h = heights.height;
  std::vector<bool> seen(heights.pixels.size(), false);
  std::vector<Hole> holes;
  std::vector<std::size_t> stack;
  for (int j0 = 0; j0 < h; ++j0)
    for (int i0 = 0; i0 < w; ++i0) {
      const std::size_t start = std::size_t(j0) * std::size_t(w) + std::size_t(i0);
      if (seen[start] || !missing(heights, i0, j0)) continue;
      Hole hole;
      hole.min_i = hole.max_i = i0;
      hole.min_j = hole.max_j = j0;
      seen[start] = true;
      stack.assign(1, start);
      while (!stack.empty()) {
        const std::size_t k = stack.back();
        stack.pop_back();
        hole.cells.push_back(k);
        const int i = int(k % std::size_t(w)), j = int(k / std::size_t(w));
        hole.min_i = std::min(hole.min_i, i), hole.max_i = std::max(hole.max_i, i);
        hole.min_j = std::min(hole.min_j, j), hole.max_j = std::max(hole.max_j, j);
        if (i == 0 || j == 0 || i == w - 1 || j == h - 1) hole.touches_border = true;
        for (const auto& [di, dj] : kNeighbours) {
          const int ni = i + di, nj = j + dj;
          if (ni < 0 || nj < 0 || ni >= w || nj >= h) continue;
          const std::size_t n = std::size_t(nj) * std::size_t(w) + std::size_t(ni);
          if (!seen[n] && missing(heights, ni, nj)) {
            seen[n] = true;
            stack.push_back(n);
          }
        }
      }
      std::sort(hole.cells.begin(), hole.cells.end());
      holes.push_back(std::move(hole));
    }
  std::stable_sort(holes.begin(), holes.end(), [](const Hole& a, const Hole& b) { return a.cells.size() > b.cells.size(); });
  return holes;
}

namespace {

// One hole: unknowns are its cells; a neighbour with a height is a boundary value, one outside the raster is
// left out (its equation then averages the neighbours that exist: a mirror at the edge).
void fill_hole(Image<float>& heights, Hole& hole) {
  const int w = heights.width, h = heights.height;
  const std::size_t n = hole.cells.size();
  auto unknown_of = [&](std::size_t cell) {
    const auto it = std::lower_bound(hole.cells.begin(), hole.cells.end(), cell);
    return it != hole.cells.end() && *it == cell ? std::ptrdiff_t(it - hole.cells.begin()) : std::ptrdiff_t(-1);
  };
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(5 * n);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(Eigen::Index(n));
  for (std::size_t u = 0; u < n; ++u) {
    const int i = int(hole.cells[u] % std::size_t(w)), j = int(hole.cells[u] / std::size_t(w));
    double degree = 0;
    for (const auto& [di, dj] : kNeighbours) {
      const int ni = i + di, nj = j + dj;
      if (ni < 0 || nj < 0 || ni >= w || nj >= h) continue;
      degree += 1;
      const std::size_t cell = std::size_t(nj) * std::size_t(w) + std::size_t(ni);
      const std::ptrdiff_t v = unknown_of(cell);
      if (v >= 0)
        entries.emplace_back(Eigen::Index(u), Eigen::Index(v), -1.0);
      else
        rhs[Eigen::Index(u)] += heights.pixels[cell];
    }
    entries.emplace_back(Eigen::Index(u), Eigen::Index(u), degree);
  }
  const auto size = Eigen::Index(n);
  Eigen::SparseMatrix<double> laplacian(size, size);
  laplacian.setFromTriplets(entries.begin(), entries.end());
  // Symmetric positive definite: every hole that is not the whole raster touches a height.
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(laplacian);
  if (solver.info() != Eigen::Success)
    throw Error("DSM hole filling: the Laplace system of a hole of " + std::to_string(n) + " cells did not factor");
  const Eigen::VectorXd filled = solver.solve(rhs);
  if (solver.info() != Eigen::Success || !filled.allFinite())
    throw Error("DSM hole filling: no finite solution for a hole of " + std::to_string(n) + " cells");
  for (std::size_t u = 0; u < n; ++u) heights.pixels[hole.cells[u]] = float(filled[Eigen::Index(u)]);
  hole.filled = true;
}

}  // namespace

void fill_holes(Image<float>& heights, std::vector<Hole>& holes, std::size_t max_cells) {
  for (Hole& hole : holes)
    if (max_cells == 0 || hole.cells.size() <= max_cells) {
      if (hole.cells.size() == heights.pixels.size()) throw Error("DSM hole filling: no cell has a height");
      fill_hole(heights, hole);
    }
}

nlohmann::json holes_report(const std::vector<Hole>& holes, double cell_area_m2, std::size_t listed) {
  std::size_t cells = 0, filled_cells = 0, filled = 0;
  for (const Hole& hole : holes) {
    cells += hole.cells.size();
    if (hole.filled) filled_cells += hole.cells.size(), ++filled;
  }
  nlohmann::json largest = nlohmann::json::array();
  for (std::size_t k = 0; k < std::min(listed, holes.size()); ++k) {
    const Hole& hole = holes[k];
    largest.push_back({{"cells", hole.cells.size()},
                       {"area_m2", double(hole.cells.size()) * cell_area_m2},
                       {"box_cells", {hole.min_i, hole.min_j, hole.max_i, hole.max_j}},
                       {"touches_border", hole.touches_border},
                       {"filled", hole.filled}});
  }
  return {{"holes", holes.size()}, {"cells", cells}, {"filled_holes", filled}, {"filled_cells", filled_cells},
          {"open_holes", holes.size() - filled}, {"largest", largest}};
}

}  // namespace umbra::dsm
