#include "shadow/shadow_pairs.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/json_reader.hpp"
#include "sensor/view_sensor.hpp"

namespace umbra::shadow {

namespace {

const io::View& view_named(const std::vector<io::View>& views, const std::string& name, const JsonRecord& where,
                           const std::string& field) {
  for (const auto& v : views)
    if (v.name == name) return v;
  where.fail(field, "no view named '" + name + "'");
}

class PairReader {
 public:
  PairReader(const std::vector<io::View>& views, const raycast::Scene& scene, const std::optional<geo::Frame>& frame)
      : views_(views), scene_(scene), frame_(frame) {}

  std::pair<ShadowPair, nlohmann::json> read(JsonRecord& p) {
    triangulations_ = nlohmann::json::object();
    ShadowPair pair;
    if (p.has("corner")) {
      pair.corner = p.vector3("corner");
    } else if (p.has("corner_pixel")) {
      pair.corner = surface(p, "corner_pixel");
    } else if (p.has("corner_pixels")) {
      pair.corner = triangulated(p, "corner_pixels");
    } else {
      p.fail("corner", "give corner [x, y, z], corner_pixel [column, row], or corner_pixels (two or more views)");
    }
    if (p.has("tip_pixel")) {
      pair.tip = surface(p, "tip_pixel");
    } else if (p.has("tip_pixels")) {
      pair.tip = triangulated(p, "tip_pixels");
    } else {
      p.fail("tip_pixel", "give tip_pixel [column, row], or tip_pixels (two or more views) for a tip off the mesh");
    }
    nlohmann::json used = {{"view", p.has("view") ? p.string("view") : std::string()},
                           {"corner", {pair.corner.x(), pair.corner.y(), pair.corner.z()}},
                           {"tip", {pair.tip.x(), pair.tip.y(), pair.tip.z()}}};
    if (!triangulations_.empty()) used["triangulated"] = triangulations_;
    return {pair, used};
  }

 private:
  // A pixel of the pair's view, through its ray onto the mesh.
  Eigen::Vector3d surface(JsonRecord& p, const std::string& field) {
    const Eigen::Vector2d pixel = p.vector2(field);
    if (!p.has("view")) p.fail("view", "needed by " + field + ": the view the pixel is in");
    const io::View& view = view_named(views_, p.string("view"), p, "view");
    const auto ray = sensor::make_sensor(view, frame_)->ray(pixel);
    const auto hit = ray ? scene_.intersect(ray->origin, ray->direction) : std::nullopt;
    if (!hit) p.fail(field, "the pixel sees no model");
    return ray->origin + hit->distance * ray->direction;
  }

  // A point the mesh lacks, from its pixel in two or more views.
  Eigen::Vector3d triangulated(JsonRecord& p, const std::string& field) {
    const auto& list = p.array(field);
    if (list.size() < 2) p.fail(field, "expected [{\"view\", \"pixel\"}, ...] in two or more views");
    std::vector<sensor::WorldRay> rays;
    for (std::size_t k = 0; k < list.size(); ++k) {
      JsonRecord c(list[k], p.where(), field + "[" + std::to_string(k) + "].");
      const io::View& other = view_named(views_, c.string("view"), c, "view");
      const auto ray = sensor::make_sensor(other, frame_)->ray(c.vector2("pixel"));
      if (!ray) c.fail("pixel", "no ray through that pixel of " + other.name);
      rays.push_back(*ray);
      c.warn_unread();
    }
    const auto t = sensor::triangulate(rays);
    triangulations_[field] = {{"views", rays.size()}, {"rms_distance", t.rms_distance}, {"max_angle_deg", t.max_angle_deg}};
    return t.point;
  }

  const std::vector<io::View>& views_;
  const raycast::Scene& scene_;
  const std::optional<geo::Frame>& frame_;
  nlohmann::json triangulations_;
};

}  // namespace

PairsFile read_shadow_pairs(const std::string& path, const std::vector<io::View>& views, const raycast::Scene& scene,
                            const std::optional<geo::Frame>& frame) {
  const nlohmann::json j = read_json_file(path);
  JsonRecord file(j, path);
  PairsFile out;
  out.used = nlohmann::json::array();
  if (file.has("up")) {
    const Eigen::Vector3d up = file.vector3("up");
    if (!(up.norm() > 0)) file.fail("up", "expected a non-zero direction");
    out.up = up.normalized();
  }
  const auto& pairs = file.array("pairs");
  PairReader reader(views, scene, frame);
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    JsonRecord p(pairs[i], path + ": pair " + std::to_string(i));
    auto [pair, used] = reader.read(p);
    p.warn_unread();
    out.pairs.push_back(pair);
    out.used.push_back(used);
  }
  file.warn_unread();
  return out;
}

nlohmann::json sun_from_shadow_pairs(const PairsFile& file, const std::optional<geo::Frame>& frame) {
  const auto estimate = estimate_sun(file.pairs);
  Eigen::Vector3d up = frame ? frame->up() : Eigen::Vector3d::UnitZ();
  std::string up_from = frame ? "frame" : "default z";
  if (file.up) {
    up = *file.up;
    up_from = "pairs file";
  }
  const Eigen::Vector3d& s = estimate.toward_sun;
  nlohmann::json out = {{"toward_sun_frame", {s.x(), s.y(), s.z()}},
                        {"elevation_above_ground_deg", std::asin(std::clamp(s.dot(up), -1.0, 1.0)) * 180 / M_PI},
                        {"up", {up.x(), up.y(), up.z()}},
                        {"up_from", up_from},
                        {"residuals_deg", estimate.residuals_deg},
                        {"rms_deg", estimate.rms_deg},
                        {"uncertainty_deg", std::isfinite(estimate.uncertainty_deg) ? nlohmann::json(estimate.uncertainty_deg)
                                                                                    : nlohmann::json("needs 3 pairs")},
                        {"pairs", file.used}};
  if (frame && frame->kind() == geo::Frame::Kind::Enu)
    out["azimuth_deg"] = std::fmod(std::atan2(s.x(), s.y()) * 180 / M_PI + 360, 360);
  return out;
}

}  // namespace umbra::shadow
