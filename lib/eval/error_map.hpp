#pragma once
// Error maps to look at (8-bit RGB): a signed error on a blue-white-red scale, an unsigned one from black through
// red to yellow, both saturating at `full_scale`; where an estimate was expected but is missing, magenta;
// where nothing was expected, black.
#include <functional>

#include "core/image.hpp"

namespace umbra::eval {

// `expected(x, y)`: whether the pixel has a reference value.
Image<std::uint8_t> error_colours(const Image<float>& error, const std::function<bool(int, int)>& expected,
                                  double full_scale, bool signed_error);

// A shadow score's map (ShadowScore::map) as colours: grey lit found lit, dark blue shadow found, red false
// alarm, yellow missed, black no model.
Image<std::uint8_t> confusion_colours(const Image<std::uint8_t>& map);

}  // namespace umbra::eval
