// umbra-make-pyramid: a square pyramid (or frustum) on a ground square, in the ENU frame of its base centre,
// with its frame file: the model of monuments like the Great Pyramid from their public figures.
#include <cmath>
#include <iostream>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "common/tool_app.hpp"
#include "geo/frame.hpp"
#include "mesh/mesh.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-make-pyramid",
                   "Writes a square pyramid with its sides facing the cardinal directions (turned by --azimuth-deg), truncated\n"
                   "at --height when --slope-deg makes it taller, standing on a ground square, in the ENU frame of its base\n"
                   "centre (object 0: ground, 1: pyramid). The example is Khufu's from its public figures.");
  app.example("umbra-make-pyramid --lat 29.97917 --lon 31.13417 --base-height 75 --side 230.3 --height 138.5 \\\n"
              "      --slope-deg 51.84 --ground 700 -o demo-out/pyramid.ply --frame-out demo-out/pyramid-frame.json");
  double lat = 0, lon = 0, base_height = 0, side = 0, height = 0, slope_deg = 0, azimuth_deg = 0, ground = 0;
  int ground_cells = 8;
  std::string output, frame_out;
  app.add_option("--lat", lat, "latitude of the base centre (WGS84 degrees)")->required();
  app.add_option("--lon", lon, "longitude of the base centre (WGS84 degrees)")->required();
  app.add_option("--base-height", base_height, "height of the base above the WGS84 ellipsoid (m)")->required();
  app.add_option("--side", side, "side of the square base (m)")->required()->check(CLI::PositiveNumber);
  app.add_option("--height", height, "height of the top (m)")->required()->check(CLI::PositiveNumber);
  app.add_option("--slope-deg", slope_deg, "slope of the faces; when steeper than side and height give, the top is a "
                                           "platform (0: a pointed pyramid)")->check(CLI::Range(0.0, 89.0));
  app.add_option("--azimuth-deg", azimuth_deg, "turn of the base from the cardinal directions, clockwise");
  app.add_option("--ground", ground, "side of the ground square around it (m), 0 for none")->check(CLI::NonNegativeNumber);
  app.add_option("--ground-cells", ground_cells, "ground squares per side")->check(CLI::Range(1, 1000));
  app.add_option("-o,--output", output, "mesh (binary PLY)")->required();
  app.add_option("--frame-out", frame_out, "frame file of the mesh's coordinates")->required();
  return app.run(argc, argv, [&] {
    using namespace umbra;
    const geo::Frame frame = geo::Frame::enu({lat, lon, base_height});
    const double half = side / 2;
    double top_half = 0;
    if (slope_deg > 0) {
      top_half = half - height / std::tan(slope_deg * M_PI / 180);
      if (top_half < -1e-9)
        throw Error("--slope-deg " + std::to_string(slope_deg) + " is too shallow to reach --height " + std::to_string(height) +
                    " over a base of " + std::to_string(side) + " m");
      top_half = std::max(top_half, 0.0);
    }
    if (ground > 0 && ground < side * 1.01) throw UsageError("--ground must be larger than --side");
    const double turn = azimuth_deg * M_PI / 180;
    // East-north coordinates of a point (u, v) of the base's own axes, turned clockwise from north.
    auto en = [&](double u, double v) {
      return Eigen::Vector2d(u * std::cos(turn) + v * std::sin(turn), -u * std::sin(turn) + v * std::cos(turn));
    };
    mesh::TriangleMesh m;
    m.object_names = {"ground", "pyramid"};
    auto vertex = [&](const Eigen::Vector2d& p, double z) {
      m.vertices.emplace_back(p.x(), p.y(), z);
      return std::uint32_t(m.vertices.size() - 1);
    };
    auto face = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t object) {
      m.faces.push_back({a, b, c});
      m.object_ids.push_back(object);
      m.source_faces.push_back(std::uint32_t(m.source_faces.size()));
    };
    if (ground > 0) {
      const double g = ground / 2;
      const int n = ground_cells;
      std::vector<std::uint32_t> grid;
      for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) grid.push_back(vertex(en(-g + ground * i / n, -g + ground * j / n), 0));
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const auto a = grid[std::size_t(j * (n + 1) + i)], b = grid[std::size_t(j * (n + 1) + i + 1)],
                     c = grid[std::size_t((j + 1) * (n + 1) + i + 1)], d = grid[std::size_t((j + 1) * (n + 1) + i)];
          face(a, b, c, 0);  // counter-clockwise seen from above: normals up
          face(a, c, d, 0);
        }
    }
    // Base corners counter-clockwise from above (SW, SE, NE, NW in the base's axes), then the top.
    const double us[4] = {-1, 1, 1, -1}, vs[4] = {-1, -1, 1, 1};
    std::uint32_t base[4], top[4];
    for (int k = 0; k < 4; ++k) base[k] = vertex(en(us[k] * half, vs[k] * half), 0);
    if (top_half > 0) {
      for (int k = 0; k < 4; ++k) top[k] = vertex(en(us[k] * top_half, vs[k] * top_half), height);
      for (int k = 0; k < 4; ++k) {
        face(base[k], base[(k + 1) % 4], top[(k + 1) % 4], 1);
        face(base[k], top[(k + 1) % 4], top[k], 1);
      }
      face(top[0], top[1], top[2], 1);
      face(top[0], top[2], top[3], 1);
    } else {
      const auto apex = vertex({0, 0}, height);
      for (int k = 0; k < 4; ++k) face(base[k], base[(k + 1) % 4], apex, 1);
    }
    mesh::write_ply(output, m);
    frame.write(frame_out);
    log("pyramid: " + std::to_string(m.num_faces()) + " faces, top platform " + std::to_string(2 * top_half) + " m");
  });
}
