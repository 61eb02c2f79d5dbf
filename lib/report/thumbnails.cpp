#include "report/thumbnails.hpp"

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
  io::write_image(thumbnail, shrunk(io::read_image_preview(source, nodata_of(source)), longest_side));
}

}  // namespace umbra::report
