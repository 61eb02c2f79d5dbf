#include "plan/flight_lines.hpp"

#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "plan/acquisition.hpp"

namespace umbra::plan {

namespace {

void check(const SurveyBlock& b) {
  if (!(b.max.x() > b.min.x()) || !(b.max.y() > b.min.y()) || !b.min.allFinite() || !b.max.allFinite())
    throw Error("plan: the survey rectangle is empty (give x0 y0 x1 y1 with x1 > x0, y1 > y0)");
  if (!(b.height > 0) || !std::isfinite(b.height)) throw Error("plan: the flying height must be positive");
  for (const double o : {b.forward_overlap, b.side_overlap})
    if (!(o >= 0 && o <= 0.95)) throw Error("plan: overlaps are shares of the footprint in [0, 0.95]");
}

// How many exposures (or lines) of footprint `size` spaced `step` apart cover `length`, centred on it.
int count_to_cover(double length, double size, double step) {
  return std::max(1, int(std::ceil((length - size) / step - 1e-9)) + 1);
}

}  // namespace

Survey survey_block(const std::string& name, const camera::Camera& camera, const SurveyBlock& block) {
  check(block);
  // The footprint of a nadir image on the ground from its principal rays through the image edges.
  const auto left = camera.ray({0, 0.5 * camera.height()}), right = camera.ray({double(camera.width()), 0.5 * camera.height()});
  const auto top = camera.ray({0.5 * camera.width(), 0}), bottom = camera.ray({0.5 * camera.width(), double(camera.height())});
  if (!left || !right || !top || !bottom) throw Error("plan: the camera has no ray through its image edges");
  Survey s;
  s.footprint_across = block.height * (right->x() / right->z() - left->x() / left->z());
  s.footprint_along = block.height * (bottom->y() / bottom->z() - top->y() / top->z());
  s.base = s.footprint_along * (1 - block.forward_overlap);
  s.line_spacing = s.footprint_across * (1 - block.side_overlap);
  // The rectangle in the block's axes: u across the lines, v along them.
  const double heading = block.heading_deg * M_PI / 180;
  const Eigen::Vector2d along(std::sin(heading), std::cos(heading)), across(along.y(), -along.x());
  Eigen::Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d corner(k & 1 ? block.max.x() : block.min.x(), k & 2 ? block.max.y() : block.min.y());
    const Eigen::Vector2d uv(corner.dot(across), corner.dot(along));
    lo = lo.cwiseMin(uv), hi = hi.cwiseMax(uv);
  }
  s.lines = count_to_cover(hi.x() - lo.x(), s.footprint_across, s.line_spacing);
  s.exposures_per_line = count_to_cover(hi.y() - lo.y(), s.footprint_along, s.base);
  if (double(s.lines) * s.exposures_per_line > 1e5)
    throw Error("plan: " + std::to_string(s.lines) + " lines of " + std::to_string(s.exposures_per_line) +
                " exposures; fly higher or over less");
  const double u0 = 0.5 * (lo.x() + hi.x()) - 0.5 * (s.lines - 1) * s.line_spacing;
  const double v0 = 0.5 * (lo.y() + hi.y()) - 0.5 * (s.exposures_per_line - 1) * s.base;
  const double z = block.ground_z + block.height;
  for (int l = 0; l < s.lines; ++l) {
    const bool back = l % 2 == 1;  // every other line flown the other way, the camera turned with the aircraft
    const Eigen::Vector2d forward = back ? Eigen::Vector2d(-along) : along;
    for (int e = 0; e < s.exposures_per_line; ++e) {
      const int k = back ? s.exposures_per_line - 1 - e : e;
      const Eigen::Vector2d xy = (u0 + l * s.line_spacing) * across + (v0 + k * s.base) * along;
      const Eigen::Vector3d eye(xy.x(), xy.y(), z);
      char label[48];
      std::snprintf(label, sizeof label, "-L%02d-%04d", l + 1, e + 1);
      // Looking down, the image's up toward the flight direction.
      s.views.push_back(virtual_view(name + label, camera, look_at(eye, eye - Eigen::Vector3d::UnitZ(),
                                                                   Eigen::Vector3d(forward.x(), forward.y(), 0))));
    }
  }
  return s;
}

}  // namespace umbra::plan
