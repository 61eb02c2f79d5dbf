#include "mesh/shapes.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"

namespace umbra::mesh {

namespace {

class MeshBuilder {
 public:
  explicit MeshBuilder(TriangleMesh& mesh) : mesh_(mesh) {}
  std::uint32_t vertex(const Eigen::Vector2d& en, double z) {
    mesh_.vertices.emplace_back(en.x(), en.y(), z);
    return std::uint32_t(mesh_.vertices.size() - 1);
  }
  void face(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t object) {
    mesh_.faces.push_back({a, b, c});
    mesh_.object_ids.push_back(object);
    mesh_.source_faces.push_back(std::uint32_t(mesh_.source_faces.size()));
  }

 private:
  TriangleMesh& mesh_;
};

void check_shape(const PyramidShape& s) {
  auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v))
      throw Error(std::string("pyramid: ") + name + " must be positive and finite, got " + shown(v));
  };
  positive(s.side, "side");
  positive(s.height, "height");
  if (!(s.slope_deg >= 0 && s.slope_deg < 90))
    throw Error("pyramid: slope must be in [0, 90) degrees, got " + std::to_string(s.slope_deg));
  if (!std::isfinite(s.azimuth_deg)) throw Error("pyramid: azimuth must be finite");
  if (!(s.ground == 0 || (std::isfinite(s.ground) && s.ground >= s.side * 1.01)))
    throw Error("pyramid: the ground square (" + std::to_string(s.ground) + " m) must be larger than the base (" +
                std::to_string(s.side) + " m), or 0 for none");
  if (s.ground_cells < 1 || s.ground_cells > 1000)
    throw Error("pyramid: ground cells must be 1..1000, got " + std::to_string(s.ground_cells));
}

}  // namespace

TriangleMesh ground_grid(double ground_half, int n) {
  if (!(ground_half > 0) || n < 1 || n > 10000) throw Error("ground grid: the size must be positive, the cells 1..10000");
  TriangleMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      m.vertices.emplace_back(-ground_half + 2 * ground_half * i / n, -ground_half + 2 * ground_half * j / n, 0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto a = std::uint32_t(j * (n + 1) + i), b = a + 1, c = a + std::uint32_t(n) + 2, d = a + std::uint32_t(n) + 1;
      m.faces.push_back({a, b, c});
      m.faces.push_back({a, c, d});
    }
  m.object_ids.assign(m.faces.size(), 0);
  for (std::size_t i = 0; i < m.faces.size(); ++i) m.source_faces.push_back(std::uint32_t(i));
  return m;
}

TriangleMesh box_on_ground(double ground_half, double box_half, double height, int n) {
  if (!(ground_half > box_half && box_half > 0 && height > 0) || n < 1 || n > 10000)
    throw Error("box on ground: the ground must be larger than the box, the sizes positive, the cells 1..10000");
  TriangleMesh m = ground_grid(ground_half, n);
  m.source_faces.clear();
  const auto base = std::uint32_t(m.vertices.size());
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(i & 1 ? box_half : -box_half, i & 2 ? box_half : -box_half, i & 4 ? height : 0);
  const std::uint32_t faces[10][3] = {{4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4}, {2, 6, 7},
                                      {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  for (const auto& f : faces) {
    m.faces.push_back({base + f[0], base + f[1], base + f[2]});
    m.object_ids.push_back(1);
  }
  for (std::size_t i = 0; i < m.faces.size(); ++i) m.source_faces.push_back(std::uint32_t(i));
  m.object_names = {"ground", "box"};
  return m;
}

Pyramid make_pyramid(const PyramidShape& shape) {
  check_shape(shape);
  const double half = shape.side / 2;
  double top_half = 0;
  if (shape.slope_deg > 0) {
    top_half = half - shape.height / std::tan(shape.slope_deg * M_PI / 180);
    if (top_half < -1e-9)
      throw Error("pyramid: a slope of " + std::to_string(shape.slope_deg) + " deg is too shallow to reach a height of " +
                  std::to_string(shape.height) + " m over a base of " + std::to_string(shape.side) + " m");
    top_half = std::max(top_half, 0.0);
  }
  const double turn = shape.azimuth_deg * M_PI / 180;
  // East-north coordinates of a point (u, v) of the base's own axes, turned clockwise from north.
  auto en = [&](double u, double v) {
    return Eigen::Vector2d(u * std::cos(turn) + v * std::sin(turn), -u * std::sin(turn) + v * std::cos(turn));
  };
  Pyramid out;
  out.top_side = 2 * top_half;
  out.mesh.object_names = {"ground", "pyramid"};
  MeshBuilder b(out.mesh);
  if (shape.ground > 0) {
    const double g = shape.ground / 2;
    const int n = shape.ground_cells;
    std::vector<std::uint32_t> grid;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) grid.push_back(b.vertex(en(-g + shape.ground * i / n, -g + shape.ground * j / n), 0));
    auto at = [&](int i, int j) { return grid[std::size_t(j * (n + 1) + i)]; };
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        b.face(at(i, j), at(i + 1, j), at(i + 1, j + 1), 0);  // counter-clockwise seen from above: normals up
        b.face(at(i, j), at(i + 1, j + 1), at(i, j + 1), 0);
      }
  }
  // Base corners counter-clockwise from above (SW, SE, NE, NW in the base's axes), then the top.
  const double us[4] = {-1, 1, 1, -1}, vs[4] = {-1, -1, 1, 1};
  std::uint32_t base[4], top[4];
  for (int k = 0; k < 4; ++k) base[k] = b.vertex(en(us[k] * half, vs[k] * half), 0);
  if (top_half > 0) {
    for (int k = 0; k < 4; ++k) top[k] = b.vertex(en(us[k] * top_half, vs[k] * top_half), shape.height);
    for (int k = 0; k < 4; ++k) {
      b.face(base[k], base[(k + 1) % 4], top[(k + 1) % 4], 1);
      b.face(base[k], top[(k + 1) % 4], top[k], 1);
    }
    b.face(top[0], top[1], top[2], 1);
    b.face(top[0], top[2], top[3], 1);
  } else {
    const auto apex = b.vertex({0, 0}, shape.height);
    for (int k = 0; k < 4; ++k) b.face(base[k], base[(k + 1) % 4], apex, 1);
  }
  return out;
}

}  // namespace umbra::mesh
