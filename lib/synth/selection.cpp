#include "synth/selection.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.hpp"

namespace umbra::synth {

double pixel_footprint(const sensor::Sensor& sensor, const Eigen::Vector3d& x, const Eigen::Vector2d& pixel,
                       const Eigen::Vector3d& toward_sensor, double range) {
  // A step across the line of sight, 1e-3 of the range: small against the scene, large against float noise.
  const Eigen::Vector3d across = toward_sensor.unitOrthogonal();
  const double step = 1e-3 * std::max(std::abs(range), 1e-9);
  const auto q = sensor.project(x + step * across);
  if (!q) return NAN;
  const double pixels = (*q - pixel).norm();
  return pixels > 0 ? step / pixels : NAN;
}

TextureFilter parse_texture_filter(const std::string& name) {
  if (name == "point") return TextureFilter::Point;
  if (name == "footprint") return TextureFilter::Footprint;
  throw Error("unknown texture filter '" + name + "' (expected point or footprint)");
}

SurfacePoint surface_point(const sensor::Sensor& sensor, const Eigen::Vector3d& x, std::uint32_t face,
                           const Eigen::Vector3d& normal, const Eigen::Vector3d& toward_view,
                           const Eigen::Vector2d& pixel, double range, const SelectionOptions& options) {
  SurfacePoint p;
  p.x = x;
  p.face = face;
  p.normal = normal;
  p.toward_view = toward_view;
  if (options.filter == TextureFilter::Footprint) {  // the filter needs the view's footprint on the surface
    p.axis_u = normal.unitOrthogonal();
    p.axis_v = normal.cross(p.axis_u);
    p.view_footprint = sensor.footprint_on_plane(pixel, x, normal, p.axis_u, p.axis_v, range);
  }
  if (options.blend > 1 && options.resolution_weight > 0) p.footprint = pixel_footprint(sensor, x, pixel, toward_view, range);
  return p;
}

namespace {

bool sees(const Source& s, int px, int py, std::uint32_t face, double range, const SelectionOptions& o) {
  const auto& ids = s.buffer.ids;
  if (px < 0 || py < 0 || px >= ids.width || py >= ids.height) return false;
  if (ids.at(px, py) == face + 1) return true;
  if (o.visibility != Visibility::FaceOrDepth || ids.at(px, py) == 0) return false;
  return std::abs(double(s.buffer.depth.at(px, py)) - range) <= o.depth_tolerance * range;
}

// Whether all 3x3 pixels around (px, py) pass the visibility test. Most of them show the face itself: compared
// a row at a time, the depth test only where they do not.
bool neighbourhood_sees(const Source& s, int px, int py, std::uint32_t face, double range, const SelectionOptions& o) {
  const auto& ids = s.buffer.ids;
  if (px < 1 || py < 1 || px + 1 >= ids.width || py + 1 >= ids.height) return false;  // a neighbour is outside
  for (int y = py - 1; y <= py + 1; ++y) {
    const std::uint32_t* row = &ids.at(px - 1, y);
    for (int dx = 0; dx < 3; ++dx)
      if (row[dx] != face + 1 && !sees(s, px - 1 + dx, y, face, range, o)) return false;
  }
  return true;
}

}  // namespace

void gather_candidates(const SourceSet& sources, const std::array<SurfacePoint, kLanes>& points,
                       const std::array<bool, kLanes>& wanted, const SelectionOptions& options, LaneCandidates& out) {
  std::array<Eigen::Vector3d, kLanes> xs, normals;
  for (int l = 0; l < kLanes; ++l) xs[l] = points[l].x, normals[l] = points[l].normal;
  std::array<std::optional<sensor::FrontView>, kLanes> views;
  for (int s = 0; s < int(sources.size()); ++s) {
    const Source& source = *sources[s];
    source.sensor->front_views(xs.data(), normals.data(), wanted.data(), kLanes, views.data());  // none: the back
    const auto& ids = source.buffer.ids;
    // The item buffer's pixel under each lane first, the tests after.
    std::array<std::uint32_t, kLanes> shown;
    std::array<int, kLanes> px, py;
    for (int l = 0; l < kLanes; ++l) {
      const auto& v = views[l];
      const bool inside = v && v->pixel.x() >= 0 && v->pixel.y() >= 0 && v->pixel.x() < source.image.width &&
                          v->pixel.y() < source.image.height;
      px[l] = inside ? int(v->pixel.x()) : -1;
      py[l] = inside ? int(v->pixel.y()) : -1;
      shown[l] = inside && px[l] < ids.width && py[l] < ids.height ? ids.at(px[l], py[l]) : 0;
    }
    for (int l = 0; l < kLanes; ++l) {
      if (px[l] < 0) continue;
      const SurfacePoint& point = points[l];
      const auto& line = views[l]->sight;
      if (shown[l] != point.face + 1 && !sees(source, px[l], py[l], point.face, line.range, options)) continue;
      // Built in place: a Candidate made on the stack and copied in stalled on its own stores.
      Candidate& c = out[l].emplace_back();
      c.source = s;
      c.pixel = views[l]->pixel;
      c.cos_orientation = point.normal.dot(line.toward_sensor);
      c.cos_priority = point.toward_view.dot(line.toward_sensor);
      c.range = line.range;
      // A blend needs every candidate's test; a single source only the winner's (choose()).
      if (options.neighbourhood && options.blend > 1) {
        c.neighbourhood_ok = neighbourhood_sees(source, px[l], py[l], point.face, line.range, options);
        c.neighbourhood_tested = true;
      }
      // The blend's resolution penalty compares footprints across the sight lines (Buehler et al.): one that
      // counted the surface's tilt too (the smallest singular value of read_candidate's source-per-new-pixel
      // map) doubled the orientation term and lost 0.9 dB on the classic scene's worst pair.
      if (options.blend > 1 && options.resolution_weight > 0 && point.footprint > 0) {
        const double own = pixel_footprint(*source.sensor, point.x, c.pixel, line.toward_sensor, line.range);
        c.resolution_penalty = std::isfinite(own) ? std::max(0.0, std::log(own / point.footprint)) : 0;
      }
    }
  }
}

namespace {

double single_source_score(const Candidate& c, const SelectionOptions& o) {
  return (o.priority ? o.priority_weight * c.cos_priority : 0) + (o.orientation ? o.orientation_weight * c.cos_orientation : 0);
}

// The best-scoring candidate that passes the neighbourhood test, testing in the order of the score (ties: the
// first); -1 where none passes. The same answer as testing all and taking the best of those that pass.
int best_in_neighbourhood(const SourceSet& sources, std::uint32_t face, std::vector<Candidate>& candidates,
                          const SelectionOptions& o) {
  for (;;) {
    int best = -1;
    for (int i = 0; i < int(candidates.size()); ++i) {
      const auto& c = candidates[i];
      if (c.neighbourhood_tested && !c.neighbourhood_ok) continue;
      if (best < 0 || single_source_score(c, o) > single_source_score(candidates[best], o)) best = i;
    }
    if (best < 0) return -1;
    Candidate& c = candidates[best];
    if (!c.neighbourhood_tested) {
      c.neighbourhood_ok = neighbourhood_sees(*sources[c.source], int(c.pixel.x()), int(c.pixel.y()), face, c.range, o);
      c.neighbourhood_tested = true;
    }
    if (c.neighbourhood_ok) return best;
  }
}

}  // namespace

Choice choose(const SourceSet& sources, std::uint32_t face, std::vector<Candidate>& candidates,
              const SelectionOptions& o) {
  Choice choice;
  if (candidates.empty()) return choice;
  // The same options come with every sample of a render: their cosine once per thread, not once per sample.
  thread_local double tangential_deg = NAN, tangential = NAN;
  if (!(o.tangential_deg == tangential_deg)) tangential_deg = o.tangential_deg, tangential = std::cos(o.tangential_deg * M_PI / 180);
  if (o.blend <= 1) {
    // The neighbourhood test first: only where no source passes it do the others count (and the pixel says so).
    int best = o.neighbourhood ? best_in_neighbourhood(sources, face, candidates, o) : -1;
    if (best < 0) {
      if (o.neighbourhood) choice.mask |= kNeighbourhoodFailed;
      double best_score = -INFINITY;
      for (int i = 0; i < int(candidates.size()); ++i) {
        const double score = single_source_score(candidates[i], o);
        if (score > best_score) best_score = score, best = i;  // ties (criteria off) keep the first source
      }
    }
    choice.count = 1;
    choice.candidate[0] = best;
    choice.weight[0] = 1;
    if (candidates[best].cos_orientation < tangential) choice.mask |= kTangential;
    return choice;
  }
  const bool any_passes = !o.neighbourhood || std::any_of(candidates.begin(), candidates.end(),
                                                           [](const Candidate& c) { return c.neighbourhood_ok; });
  if (!any_passes) choice.mask |= kNeighbourhoodFailed;
  const auto in_pool = [&](const Candidate& c) { return !o.neighbourhood || !any_passes || c.neighbourhood_ok; };
  // Unstructured-lumigraph blending: penalties, the n best, weights falling to zero at the (n+1)-th penalty.
  std::vector<std::pair<double, int>> ranked;
  for (int i = 0; i < int(candidates.size()); ++i) {
    const auto& c = candidates[i];
    if (!in_pool(c)) continue;
    const double penalty = (o.priority ? o.priority_weight * (1 - c.cos_priority) : 0) +
                           (o.orientation ? o.orientation_weight * (1 - c.cos_orientation) : 0) +
                           o.resolution_weight * c.resolution_penalty;
    ranked.emplace_back(std::max(penalty, 0.0), i);
  }
  std::sort(ranked.begin(), ranked.end());
  const int n = std::min({o.blend, kMaxBlend, int(ranked.size())});
  const double threshold = int(ranked.size()) > n ? ranked[n].first : 2 * ranked[n - 1].first;
  double total = 0;
  for (int k = 0; k < n; ++k) {
    const double p = std::max(ranked[k].first, 1e-9);
    const double w = threshold > p ? (1 - p / threshold) / p : 0;
    choice.candidate[k] = ranked[k].second;
    choice.weight[k] = w;
    total += w;
  }
  if (!(total > 0)) {  // equal penalties: equal weights
    for (int k = 0; k < n; ++k) choice.weight[k] = 1;
    total = n;
  }
  for (int k = 0; k < n; ++k) choice.weight[k] /= total;
  choice.count = n;
  if (candidates[choice.candidate[0]].cos_orientation < tangential) choice.mask |= kTangential;
  return choice;
}

namespace {

// A source's values are already its own pixel's average: of a side of the new pixel's footprint `side` source
// pixels long, only the length beyond one pixel is left to the taps (blurs add as variances).
Eigen::Vector2d net_side(const Eigen::Vector2d& side) {
  const double length = side.norm();
  return length > 1 ? Eigen::Vector2d(side * (std::sqrt(length * length - 1) / length)) : Eigen::Vector2d::Zero();
}

}  // namespace

void read_candidate(const Source& source, const Candidate& c, const SurfacePoint& point, const SelectionOptions& o,
                    Interpolation how, float* values) {
  const int channels = source.image.channels;
  if (o.filter == TextureFilter::Point || !point.view_footprint.allFinite()) return source.sample(c.pixel, how, values);
  // Source pixels per new-view pixel, asked of the chosen candidates only: the source's projection on the
  // plane times the new view's footprint there.
  const Eigen::Matrix2d to_source =
      sensor::projection_on_plane(*source.sensor, point.x, c.pixel, point.axis_u, point.axis_v, c.range) * point.view_footprint;
  if (!to_source.allFinite()) return source.sample(c.pixel, how, values);
  // The new pixel's square (filter_width on a side) is a parallelogram in the source: taps on a grid over it,
  // as many along each side as the source has pixels there (at least one, at most max_taps).
  const Eigen::Vector2d side_x = net_side(o.filter_width * to_source.col(0));
  const Eigen::Vector2d side_y = net_side(o.filter_width * to_source.col(1));
  const int nx = int(std::clamp(std::ceil(side_x.norm()), 1.0, double(std::max(o.max_taps, 1))));
  const int ny = int(std::clamp(std::ceil(side_y.norm()), 1.0, double(std::max(o.max_taps, 1))));
  if (nx == 1 && ny == 1) return source.sample(c.pixel, how, values);
  std::array<double, 4> sum{};
  std::array<float, 4> tap{};
  int used = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const Eigen::Vector2d at = c.pixel + ((i + 0.5) / nx - 0.5) * side_x + ((j + 0.5) / ny - 0.5) * side_y;
      // A tap over another face (an occluder, the surface's own outline) is left out: the point's face only.
      if (!(at.x() >= 0 && at.y() >= 0) || !sees(source, int(at.x()), int(at.y()), point.face, c.range, o)) continue;
      source.sample(at, how, tap.data());
      for (int k = 0; k < channels; ++k) sum[k] += tap[k];
      ++used;
    }
  if (used == 0) return source.sample(c.pixel, how, values);
  for (int k = 0; k < channels; ++k) values[k] = float(sum[k] / used);
}

}  // namespace umbra::synth
