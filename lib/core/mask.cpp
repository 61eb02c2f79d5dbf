#include "core/mask.hpp"

#include <vector>

namespace umbra {

Image<std::uint8_t> dilate_square(const Image<std::uint8_t>& mask, int radius) {
  const int w = mask.width, h = mask.height;
  Image<std::uint8_t> rows(w, h, 1, 0), out(w, h, 1, 0);
  for (int y = 0; y < h; ++y) {
    int last = -1000000;  // column of the latest set pixel seen from the left
    std::vector<int> next(std::size_t(w), 1000000);
    for (int x = w - 1, seen = 1000000; x >= 0; --x) {
      if (mask.at(x, y)) seen = x;
      next[std::size_t(x)] = seen;
    }
    for (int x = 0; x < w; ++x) {
      if (mask.at(x, y)) last = x;
      rows.at(x, y) = (x - last <= radius || next[std::size_t(x)] - x <= radius) ? 1 : 0;
    }
  }
  for (int x = 0; x < w; ++x) {
    int last = -1000000;
    std::vector<int> next(std::size_t(h), 1000000);
    for (int y = h - 1, seen = 1000000; y >= 0; --y) {
      if (rows.at(x, y)) seen = y;
      next[std::size_t(y)] = seen;
    }
    for (int y = 0; y < h; ++y) {
      if (rows.at(x, y)) last = y;
      out.at(x, y) = (y - last <= radius || next[std::size_t(y)] - y <= radius) ? 1 : 0;
    }
  }
  return out;
}

}  // namespace umbra
