#pragma once
// A shadow detector's mask scored against a render's shadow truth (shadow::Mask: lit, attached, cast, no model):
// intersection over union, precision and recall of "in shadow" (attached or cast) over the pixels that see the
// model, overall and per object, and how much of each kind of shadow was found.
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/image.hpp"

namespace umbra::eval {

struct Confusion {
  std::size_t true_positive = 0, false_positive = 0, false_negative = 0, true_negative = 0;
  double iou() const;        // NaN when neither mask has a shadow pixel
  double precision() const;  // NaN without detections
  double recall() const;     // NaN without true shadow
  double f1() const;
  nlohmann::json to_json() const;
};

struct ShadowScore {
  Confusion all;
  std::map<std::uint32_t, Confusion> per_object;  // by object id + 1 (the object layer's value)
  double recall_cast = 0, recall_attached = 0;    // NaN where the truth has none of that kind
  std::size_t penumbra_pixels = 0;                 // seeing part of the sun's disc: left out of the counts
  Image<std::uint8_t> map;  // 0 no model, 1 true negative, 2 true positive, 3 false positive, 4 false negative
  nlohmann::json to_json(const std::vector<std::string>& object_names = {}) const;
};

// `detected`: non-zero where the detector says shadow; `objects`: empty or the render's object layer.
// Throws umbra::Error when sizes differ.
ShadowScore score_shadow(const Image<std::uint8_t>& detected, const Image<std::uint8_t>& truth,
                         const Image<std::uint32_t>& objects);

}  // namespace umbra::eval
