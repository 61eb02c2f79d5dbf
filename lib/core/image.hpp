#pragma once
// A raster of any pixel type: item buffers (uint32), depths and photos (float), masks and previews (uint8).
// Reading and writing files is io/image.hpp's business.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/pixel_allocator.hpp"

namespace umbra {

template <typename T>
struct Image {
  int width = 0, height = 0, channels = 1;
  std::vector<T, PixelAllocator<T>> pixels;  // row-major, interleaved channels

  Image() = default;
  Image(int w, int h, int c, T fill = T{}) : width(w), height(h), channels(c), pixels(std::size_t(w) * h * c, fill) {}
  // For a raster a decoder or a file read is about to fill: its pixels are not set (not even zeroed).
  static Image unfilled(int w, int h, int c) {
    Image image;
    image.width = w, image.height = h, image.channels = c;
    image.pixels.resize(std::size_t(w) * h * c);
    return image;
  }
  T& at(int x, int y, int c = 0) { return pixels[(std::size_t(y) * width + x) * channels + c]; }
  const T& at(int x, int y, int c = 0) const { return pixels[(std::size_t(y) * width + x) * channels + c]; }
};

}  // namespace umbra
