#include "register/edges.hpp"

#include <tbb/parallel_for.h>

#include <cmath>

namespace umbra::registration {

Image<float> model_edge_strength(const Image<std::uint32_t>& ids, const Image<float>& depth,
                                     const mesh::TriangleMesh& mesh, const BoundaryOptions& options) {
  const int w = ids.width, h = ids.height;
  Image<float> out(w, h, 1, 0.f);
  const double crease_chord = std::max(2 * std::sin(options.crease_deg * M_PI / 360), 1e-3);
  const Eigen::Vector3d up = options.up.normalized();
  const std::vector<Eigen::Vector3d> normals = options.creases ? mesh.face_normals() : std::vector<Eigen::Vector3d>{};
  auto strength = [&](int x0, int y0, int x1, int y1) -> float {
    const std::uint32_t a = ids.at(x0, y0), b = ids.at(x1, y1);
    if (a == b) return 0;
    auto outline = [&](std::uint32_t near) {
      if (!options.silhouettes) return 0.f;
      const bool mesh_end = options.border_faces && (*options.border_faces)[near - 1];
      return mesh_end && !options.mesh_ends ? 0.f : 1.f;
    };
    if (a == 0 || b == 0) return outline(a == 0 ? b : a);
    const double da = depth.at(x0, y0), db = depth.at(x1, y1);
    if (std::abs(da - db) > options.depth_jump * std::min(da, db)) return outline(da < db ? a : b);
    if (mesh.object_ids[a - 1] != mesh.object_ids[b - 1]) return options.object_changes ? 1.f : 0.f;
    if (!options.creases) return 0.f;
    if (options.crease_side != BoundaryOptions::CreaseSide::Any) {
      const bool under = normals[a - 1].dot(up) < -0.5 || normals[b - 1].dot(up) < -0.5;
      if (under != (options.crease_side == BoundaryOptions::CreaseSide::NextToUnderside)) return 0.f;
    }
    return float(std::min(1.0, (normals[a - 1] - normals[b - 1]).norm() / crease_chord));
  };
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      float s = 0;
      if (x + 1 < w) s = std::max(s, strength(x, y, x + 1, y));
      if (y + 1 < h) s = std::max(s, strength(x, y, x, y + 1));
      if (x > 0) s = std::max(s, strength(x - 1, y, x, y));
      if (y > 0) s = std::max(s, strength(x, y - 1, x, y));
      out.at(x, y) = s;
    }
  });
  return out;
}

Image<float> model_boundaries(const Image<float>& strength) {
  Image<float> out = strength;
  for (auto& v : out.pixels) v = v >= 1 ? 1.f : 0.f;
  return out;
}

Image<float> gradient_magnitude(const Image<float>& g) {
  const int w = g.width, h = g.height;
  Image<float> out(w, h, 1, 0.f);
  tbb::parallel_for(1, h - 1, [&](int y) {
    for (int x = 1; x < w - 1; ++x) {
      const float gx = (g.at(x + 1, y - 1) + 2 * g.at(x + 1, y) + g.at(x + 1, y + 1)) -
                       (g.at(x - 1, y - 1) + 2 * g.at(x - 1, y) + g.at(x - 1, y + 1));
      const float gy = (g.at(x - 1, y + 1) + 2 * g.at(x, y + 1) + g.at(x + 1, y + 1)) -
                       (g.at(x - 1, y - 1) + 2 * g.at(x, y - 1) + g.at(x + 1, y - 1));
      out.at(x, y) = std::sqrt(gx * gx + gy * gy) / 8;
    }
  });
  return out;
}

Image<float> blur(const Image<float>& image, int passes) {
  Image<float> a = image, b = Image<float>::unfilled(image.width, image.height, image.channels);
  const int w = image.width, h = image.height;
  constexpr float k0 = 1 / 16.f, k1 = 4 / 16.f, k2 = 6 / 16.f;
  // Each tap in the same order as a loop over k = -2..2 from 0 (the same floats to the bit), with the rows'
  // interiors and whole columns free of clamps so that the compiler can vectorise them: a registration blurs
  // dozens of full images.
  auto tap5 = [](float p0, float p1, float p2, float p3, float p4) {
    float s = 0;
    s += k0 * p0;
    s += k1 * p1;
    s += k2 * p2;
    s += k1 * p3;
    s += k0 * p4;
    return s;
  };
  for (int p = 0; p < passes; ++p) {
    tbb::parallel_for(0, h, [&](int y) {
      const float* in = &a.at(0, y);
      float* out = &b.at(0, y);
      auto at = [&](int x) { return in[std::clamp(x, 0, w - 1)]; };
      for (int x = 0; x < std::min(2, w); ++x) out[x] = tap5(at(x - 2), at(x - 1), at(x), at(x + 1), at(x + 2));
      for (int x = 2; x + 2 < w; ++x) out[x] = tap5(in[x - 2], in[x - 1], in[x], in[x + 1], in[x + 2]);
      for (int x = std::max(2, w - 2); x < w; ++x) out[x] = tap5(at(x - 2), at(x - 1), at(x), at(x + 1), at(x + 2));
    });
    tbb::parallel_for(0, h, [&](int y) {
      const float* rows[5];
      for (int k = -2; k <= 2; ++k) rows[k + 2] = &b.at(0, std::clamp(y + k, 0, h - 1));
      float* out = &a.at(0, y);
      for (int x = 0; x < w; ++x) out[x] = tap5(rows[0][x], rows[1][x], rows[2][x], rows[3][x], rows[4][x]);
    });
  }
  return a;
}

}  // namespace umbra::registration
