#include "register/predicted_edges.hpp"

#include <algorithm>
#include <cmath>

#include "register/edges.hpp"
#include "shadow/shadow_buffer.hpp"

namespace umbra::registration {

namespace {

PredictedEdges edges_from(const mesh::TriangleMesh& mesh, const raycast::ItemBuffer& buffer,
                          const shadow::ShadowBuffer& shadows, const PredictedEdgeOptions& options) {
  BoundaryOptions outlines;
  outlines.creases = false;
  PredictedEdges out;
  out.boundaries = model_boundaries(model_edge_strength(buffer.ids, buffer.depth, mesh, outlines));
  for (const float b : out.boundaries.pixels) out.outline_pixels += b > 0;
  const int w = shadows.delta_cos.width, h = shadows.delta_cos.height;
  out.shading = Image<float>(w, h, 1, NAN);
  for (std::size_t i = 0; i < out.shading.pixels.size(); ++i)
    if (shadows.mask.pixels[i] != shadow::kNoModel)
      out.shading.pixels[i] = float(options.ambient + (1 - options.ambient) * shadows.delta_cos.pixels[i]);
  // Edges as a sensor sees them: the prediction blurred as a point spread would ([1 4 6 4 1] once), its Sobel
  // gradient, and the ridge of that gradient (non-maximum suppression across it, ties kept: a step between
  // two pixels marks both). A change spread over several facets of a rounded break is one edge, at its middle;
  // a ramp of small changes is none.
  Image<float> filled = out.shading;
  for (float& v : filled.pixels)
    if (!(v == v)) v = 0;
  const Image<float> soft = blur(filled, 1);
  Image<float> gx(w, h, 1, 0.f), gy(w, h, 1, 0.f), magnitude(w, h, 1, 0.f);
  auto near_no_model = [&](int x, int y) {
    for (int j = -2; j <= 2; ++j)
      for (int i = -2; i <= 2; ++i) {
        const int xx = std::clamp(x + i, 0, w - 1), yy = std::clamp(y + j, 0, h - 1);
        if (!(out.shading.at(xx, yy) == out.shading.at(xx, yy))) return true;
      }
    return false;
  };
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      if (near_no_model(x, y)) continue;  // the outline's business
      gx.at(x, y) = ((soft.at(x + 1, y - 1) + 2 * soft.at(x + 1, y) + soft.at(x + 1, y + 1)) -
                     (soft.at(x - 1, y - 1) + 2 * soft.at(x - 1, y) + soft.at(x - 1, y + 1))) / 8;
      gy.at(x, y) = ((soft.at(x - 1, y + 1) + 2 * soft.at(x, y + 1) + soft.at(x + 1, y + 1)) -
                     (soft.at(x - 1, y - 1) + 2 * soft.at(x, y - 1) + soft.at(x + 1, y - 1))) / 8;
      magnitude.at(x, y) = std::hypot(gx.at(x, y), gy.at(x, y));
    }
  // A step of `min_contrast` blurred once rises by 3/8 of it per pixel at its steepest.
  const float threshold = float(0.375 * options.min_contrast);
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      const float m = magnitude.at(x, y);
      if (m < threshold) continue;
      // The neighbours across the edge, along the gradient rounded to one of four directions.
      const double angle = std::atan2(gy.at(x, y), gx.at(x, y));
      const int sector = int(std::lround(angle / (M_PI / 4))) & 3;
      constexpr int dx[4] = {1, 1, 0, -1}, dy[4] = {0, 1, 1, 1};
      if (magnitude.at(x + dx[sector], y + dy[sector]) > m || magnitude.at(x - dx[sector], y - dy[sector]) > m) continue;
      if (out.boundaries.at(x, y) <= 0) ++out.shading_edge_pixels;
      out.boundaries.at(x, y) = 1;
    }
  return out;
}

}  // namespace

PredictedEdges predicted_edges(const raycast::Scene& scene, const mesh::TriangleMesh& mesh, const sensor::Sensor& sensor,
                               const raycast::ItemBuffer& buffer, const Eigen::Vector3d& toward_sun,
                               const PredictedEdgeOptions& options) {
  return edges_from(mesh, buffer, shadow::render_shadow_buffer(scene, sensor, toward_sun), options);
}

PredictedEdges predicted_edges(const mesh::TriangleMesh& mesh, const shadow::ShadowBuffer& shadows,
                               const PredictedEdgeOptions& options) {
  return edges_from(mesh, shadow::item_buffer_of(shadows), shadows, options);
}

}  // namespace umbra::registration
