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

}  // namespace umbra::eval
