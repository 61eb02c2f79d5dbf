#include "eval/error_map.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace umbra::eval {

namespace {

using Rgb = std::array<std::uint8_t, 3>;

std::uint8_t byte(double v) { return std::uint8_t(std::lround(255 * std::clamp(v, 0.0, 1.0))); }

// t in [-1, 1]: blue, white at 0, red.
Rgb diverging(double t) {
  t = std::clamp(t, -1.0, 1.0);
  return t < 0 ? Rgb{byte(1 + t), byte(1 + t), 255} : Rgb{255, byte(1 - t), byte(1 - t)};
}

// t in [0, 1]: black, red, yellow, white at the top.
Rgb sequential(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return {byte(3 * t), byte(3 * t - 1), byte(3 * t - 2)};
}

}  // namespace

Image<std::uint8_t> error_colours(const Image<float>& error, const std::function<bool(int, int)>& expected,
                                  double full_scale, bool signed_error) {
  Image<std::uint8_t> out(error.width, error.height, 3, 0);
  const double scale = full_scale > 0 ? full_scale : 1;
  for (int y = 0; y < error.height; ++y)
    for (int x = 0; x < error.width; ++x) {
      const float e = error.at(x, y);
      Rgb c{0, 0, 0};
      if (std::isfinite(e)) c = signed_error ? diverging(e / scale) : sequential(std::abs(e) / scale);
      else if (expected(x, y)) c = {255, 0, 255};
      for (int k = 0; k < 3; ++k) out.at(x, y, k) = c[std::size_t(k)];
    }
  return out;
}

Image<std::uint8_t> confusion_colours(const Image<std::uint8_t>& map) {
  static const Rgb colours[5] = {{0, 0, 0}, {170, 170, 170}, {30, 60, 160}, {230, 40, 40}, {250, 210, 0}};
  Image<std::uint8_t> out(map.width, map.height, 3, 0);
  for (std::size_t i = 0; i < map.pixels.size(); ++i)
    for (int k = 0; k < 3; ++k) out.pixels[3 * i + std::size_t(k)] = colours[map.pixels[i] % 5][std::size_t(k)];
  return out;
}

}  // namespace umbra::eval
