#include "eval/shadow_score.hpp"

#include <cmath>

#include "core/error.hpp"
#include "eval/report_values.hpp"
#include "shadow/shadow_buffer.hpp"

namespace umbra::eval {

namespace {

double ratio(std::size_t a, std::size_t b) { return b ? double(a) / double(b) : NAN; }

void count(Confusion& c, bool shadow, bool said_shadow) {
  if (shadow) (said_shadow ? c.true_positive : c.false_negative)++;
  else (said_shadow ? c.false_positive : c.true_negative)++;
}

}  // namespace

double Confusion::iou() const { return ratio(true_positive, true_positive + false_positive + false_negative); }
double Confusion::precision() const { return ratio(true_positive, true_positive + false_positive); }
double Confusion::recall() const { return ratio(true_positive, true_positive + false_negative); }
double Confusion::f1() const { return ratio(2 * true_positive, 2 * true_positive + false_positive + false_negative); }

nlohmann::json Confusion::to_json() const {
  return {{"iou", nullable(iou())}, {"precision", nullable(precision())}, {"recall", nullable(recall())}, {"f1", nullable(f1())},
          {"true_positive", true_positive}, {"false_positive", false_positive}, {"false_negative", false_negative},
          {"true_negative", true_negative}};
}

nlohmann::json ShadowScore::to_json(const std::vector<std::string>& object_names) const {
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& [id, c] : per_object) {
    nlohmann::json o = c.to_json();
    o["object"] = id - 1;
    if (id - 1 < object_names.size() && !object_names[id - 1].empty()) o["name"] = object_names[id - 1];
    objects.push_back(o);
  }
  nlohmann::json j = all.to_json();
  j["recall_cast"] = nullable(recall_cast);
  j["recall_attached"] = nullable(recall_attached);
  j["penumbra_pixels_not_scored"] = penumbra_pixels;
  j["objects"] = objects;
  return j;
}

ShadowScore score_shadow(const Image<std::uint8_t>& detected, const Image<std::uint8_t>& truth,
                         const Image<std::uint32_t>& objects) {
  if (detected.width != truth.width || detected.height != truth.height)
    throw Error("shadow score: the detection is " + std::to_string(detected.width) + " x " +
                std::to_string(detected.height) + ", the truth " + std::to_string(truth.width) + " x " +
                std::to_string(truth.height));
  if (!objects.pixels.empty() && (objects.width != truth.width || objects.height != truth.height))
    throw Error("shadow score: the object layer's size differs from the truth's");
  ShadowScore score;
  score.map = Image<std::uint8_t>(truth.width, truth.height, 1, 0);
  std::size_t cast = 0, cast_found = 0, attached = 0, attached_found = 0;
  for (int y = 0; y < truth.height; ++y)
    for (int x = 0; x < truth.width; ++x) {
      const std::uint8_t t = truth.at(x, y);
      if (t == shadow::kNoModel) continue;
      if (t == shadow::kPenumbra) {  // part of the sun: neither shadow nor not, so not scored
        ++score.penumbra_pixels;
        continue;
      }
      const bool shadow = t != shadow::kLit, said = detected.at(x, y, 0) != 0;
      count(score.all, shadow, said);
      if (!objects.pixels.empty() && objects.at(x, y) != 0) count(score.per_object[objects.at(x, y)], shadow, said);
      if (t == shadow::kCast) ++cast, cast_found += said;
      if (t == shadow::kAttached) ++attached, attached_found += said;
      score.map.at(x, y) = shadow ? (said ? 2 : 4) : (said ? 3 : 1);
    }
  score.recall_cast = ratio(cast_found, cast);
  score.recall_attached = ratio(attached_found, attached);
  return score;
}

}  // namespace umbra::eval
