#include "report/thumbnails.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "geo/geotiff.hpp"
#include "io/image.hpp"

namespace umbra::report {

namespace {

// A GeoTIFF's nodata value, when the file is one.
std::optional<double> nodata_of(const std::string& path) {
  try {
    return geo::read_geotiff_info(path).nodata;
  } catch (const Error&) {
    return std::nullopt;  // not a GeoTIFF: no nodata to mask
  }
}

Image<std::uint8_t> stretched(const std::string& path) {
  if (io::is_8bit(path)) return io::read_image_u8(path);
  Image<float> image = io::read_image_float(path);
  if (const auto nodata = nodata_of(path))
    for (float& v : image.pixels)
      if (v == float(*nodata)) v = NAN;
  std::vector<float> values;
  for (const float v : image.pixels)
    if (std::isfinite(v)) values.push_back(v);
  Image<std::uint8_t> out(image.width, image.height, std::min(image.channels, 3), 0);
  if (values.empty()) return out;
  std::sort(values.begin(), values.end());
  const float lo = values[std::size_t(0.005 * double(values.size() - 1))];
  const float hi = std::max(values[std::size_t(0.995 * double(values.size() - 1))], lo + 1e-6f);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      for (int c = 0; c < out.channels; ++c) {
        const float v = image.at(x, y, c);
        out.at(x, y, c) = std::isfinite(v) ? std::uint8_t(std::lround(255 * std::clamp((v - lo) / (hi - lo), 0.f, 1.f))) : 0;
      }
  return out;
}

Image<std::uint8_t> shrunk(const Image<std::uint8_t>& in, int longest_side) {
  const int factor = std::max(1, int(std::ceil(double(std::max(in.width, in.height)) / longest_side)));
  if (factor == 1) return in;
  const int channels = std::min(in.channels, 3);
  Image<std::uint8_t> out(in.width / factor, in.height / factor, channels, 0);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < channels; ++c) {
        int sum = 0;
        for (int dy = 0; dy < factor; ++dy)
          for (int dx = 0; dx < factor; ++dx) sum += in.at(x * factor + dx, y * factor + dy, c);
        out.at(x, y, c) = std::uint8_t(sum / (factor * factor));
      }
  return out;
}

}  // namespace

void write_thumbnail(const std::string& source, const std::string& thumbnail, int longest_side) {
  io::write_image(thumbnail, shrunk(stretched(source), longest_side));
}

}  // namespace umbra::report
