#include "synth/ground_truth_points.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>


namespace umbra::synth {

GroundTruthPoints ground_truth_points(const raycast::Scene& scene, const sensor::Sensor& actual,
                                      const sensor::Sensor* ideal, const Image<std::uint32_t>& faces,
                                      const Image<float>& range, const std::optional<geo::Frame>& frame) {
  const int w = range.width, h = range.height;
  GroundTruthPoints out;
  out.ground = Image<double>(w, h, 3, NAN);
  const bool geodetic = frame && frame->georeferenced();
  if (geodetic) out.geodetic = Image<double>(w, h, 3, NAN);
  if (ideal) {
    out.ideal_pixel = Image<double>(w, h, 2, NAN);
    out.displacement = Image<float>(w, h, 2, NAN);
  }
  tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y)
      for (int x = 0; x < w; ++x) {
        const float r = range.at(x, y);
        const std::uint32_t face = faces.at(x, y);
        if (!std::isfinite(r) || face == 0) continue;
        const Eigen::Vector2d pixel(x + 0.5, y + 0.5);
        const auto ray = actual.ray(pixel);
        if (!ray) continue;
        const double t = scene.exact_distance(face - 1, ray->origin, ray->direction, double(r));
        const Eigen::Vector3d point = ray->origin + t * ray->direction;
        for (int c = 0; c < 3; ++c) out.ground.at(x, y, c) = point[c];
        if (geodetic) {
          const auto g = frame->geodetic_from_local(point);
          out.geodetic.at(x, y, 0) = g.lon_deg;
          out.geodetic.at(x, y, 1) = g.lat_deg;
          out.geodetic.at(x, y, 2) = g.h_m;
        }
        if (!ideal) continue;
        const auto p = ideal->project_near(point, pixel);  // errors move pixels by little
        if (!p) continue;
        for (int c = 0; c < 2; ++c) {
          out.ideal_pixel.at(x, y, c) = (*p)[c];
          out.displacement.at(x, y, c) = float((*p)[c] - pixel[c]);
        }
      }
  });
  return out;
}

}  // namespace umbra::synth
