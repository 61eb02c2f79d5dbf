#pragma once
// Binary masks (0/1 images).
#include <cstdint>

#include "core/image.hpp"

namespace umbra {

// Square dilation of a 0/1 mask by `radius` pixels (separable running maximum).
Image<std::uint8_t> dilate_square(const Image<std::uint8_t>& mask, int radius);

}  // namespace umbra
