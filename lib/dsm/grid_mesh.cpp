#include "dsm/grid_mesh.hpp"

#include <cmath>

#include "core/error.hpp"

namespace umbra::dsm {

namespace {

// A cell's corner slots run counter-clockwise seen from above on the map (east right, north up): 0 south-west
// (i, j+1), 1 south-east (i+1, j+1), 2 north-east (i+1, j), 3 north-west (i, j).
constexpr std::uint32_t kNone = 0xFFFFFFFFu;

struct Grid {
  const Image<float>& heights;
  bool valid(int i, int j) const {
    return i >= 0 && j >= 0 && i < heights.width && j < heights.height && heights.at(i, j) == heights.at(i, j);
  }
  std::size_t cell(int i, int j) const { return std::size_t(j) * std::size_t(heights.width) + std::size_t(i); }
};

// The vertices at corner (ci, cj): the cells around it (north-west, north-east, south-east, south-west, so that
// consecutive ones share an edge) joined where continuous; one vertex per group at the group's mean height.
// `corner_vertex[cell][k]` receives the vertex for each cell's corner slot k (that order).
void corner_vertices(const Grid& grid, int ci, int cj, double wall_step, GridMesh& mesh,
                     std::vector<std::array<std::uint32_t, 4>>& corner_vertex) {
  const std::array<std::array<int, 2>, 4> around{{{ci - 1, cj - 1}, {ci, cj - 1}, {ci, cj}, {ci - 1, cj}}};
  // Which of its corners this one is, for each cell around: NW cell -> its SE (1), NE -> SW (0), SE -> NW (3),
  // SW -> NE (2).
  constexpr std::array<int, 4> slot{1, 0, 3, 2};
  std::array<int, 4> group{0, 1, 2, 3};
  std::array<bool, 4> present{};
  int valid_cells = 0;
  for (int a = 0; a < 4; ++a) valid_cells += (present[a] = grid.valid(around[a][0], around[a][1]));
  if (valid_cells == 0) return;
  auto root = [&](int a) {
    while (group[a] != a) a = group[a];
    return a;
  };
  for (int a = 0; a < 4; ++a) {
    const int b = (a + 1) % 4;
    if (!present[a] || !present[b]) continue;
    const double ha = grid.heights.at(around[a][0], around[a][1]), hb = grid.heights.at(around[b][0], around[b][1]);
    if (std::abs(ha - hb) <= wall_step) group[root(b)] = root(a);
  }
  int groups = 0;
  std::array<std::uint32_t, 4> vertex_of_root{kNone, kNone, kNone, kNone};
  for (int a = 0; a < 4; ++a) {
    if (!present[a]) continue;
    const int r = root(a);
    if (vertex_of_root[r] == kNone) {
      double sum = 0;
      int count = 0;
      for (int b = 0; b < 4; ++b)
        if (present[b] && root(b) == r) sum += grid.heights.at(around[b][0], around[b][1]), ++count;
      vertex_of_root[r] = std::uint32_t(mesh.points.size());
      mesh.points.emplace_back(ci, cj, sum / count);
      mesh.fixed.push_back(false);
      ++groups;
    }
    corner_vertex[grid.cell(around[a][0], around[a][1])][std::size_t(slot[a])] = vertex_of_root[r];
  }
  // A corner with cells of several heights (a wall) or with a side without data (the open border) must stay.
  const bool fixed = groups > 1 || valid_cells < 4;
  for (int r = 0; r < 4; ++r)
    if (vertex_of_root[r] != kNone) mesh.fixed[vertex_of_root[r]] = fixed;
}

// The wall along the edge that runs from corner p to corner q in cell a's fan, where cell b (across that edge)
// has its own vertices bp, bq at those corners: the quad q, p, bp, bq, whose halfedges run opposite to both
// cells' fans.
void add_wall(GridMesh& mesh, std::uint32_t p, std::uint32_t q, std::uint32_t bp, std::uint32_t bq,
              std::uint32_t higher_cell) {
  if (p == bp && q == bq) return;
  ++mesh.walls;
  for (const std::uint32_t v : {p, q, bp, bq}) mesh.fixed[v] = true;  // a wall that tapers to nothing stays too
  auto add = [&](std::uint32_t p, std::uint32_t q, std::uint32_t r) {
    if (p == q || q == r || r == p) return;
    mesh.faces.push_back({p, q, r});
    mesh.face_cells.push_back(higher_cell);
    ++mesh.wall_faces;
  };
  add(q, p, bp);
  add(q, bp, bq);
}

}  // namespace

GridMesh triangulate_grid(const Image<float>& heights, double wall_step) {
  if (!(wall_step >= 0)) throw Error("DSM triangulation: the wall step must be zero or more");
  const Grid grid{heights};
  const int w = heights.width, h = heights.height;
  GridMesh mesh;
  std::vector<std::array<std::uint32_t, 4>> corner_vertex(heights.pixels.size(), {kNone, kNone, kNone, kNone});
  for (int cj = 0; cj <= h; ++cj)
    for (int ci = 0; ci <= w; ++ci) corner_vertices(grid, ci, cj, wall_step, mesh, corner_vertex);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      if (!grid.valid(i, j)) continue;
      const std::uint32_t cell = std::uint32_t(grid.cell(i, j));
      const std::uint32_t centre = std::uint32_t(mesh.points.size());
      mesh.points.emplace_back(i + 0.5, j + 0.5, heights.at(i, j));
      mesh.fixed.push_back(false);
      const auto& corners = corner_vertex[cell];
      for (std::size_t k = 0; k < 4; ++k) {
        mesh.faces.push_back({centre, corners[k], corners[(k + 1) % 4]});
        mesh.face_cells.push_back(cell);
      }
      // Walls on the east side (SE -> NE; the neighbour's SW and NW) and the south side (SW -> SE; the
      // neighbour's NW and NE): each shared edge once.
      if (grid.valid(i + 1, j)) {
        const std::uint32_t east = std::uint32_t(grid.cell(i + 1, j));
        const auto& b = corner_vertex[east];
        add_wall(mesh, corners[1], corners[2], b[0], b[3], heights.at(i, j) >= heights.at(i + 1, j) ? cell : east);
      }
      if (grid.valid(i, j + 1)) {
        const std::uint32_t south = std::uint32_t(grid.cell(i, j + 1));
        const auto& b = corner_vertex[south];
        add_wall(mesh, corners[0], corners[1], b[3], b[2], heights.at(i, j) >= heights.at(i, j + 1) ? cell : south);
      }
    }
  return mesh;
}

}  // namespace umbra::dsm
