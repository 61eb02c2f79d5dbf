#include "synth/source_image.hpp"

#include <OpenImageIO/imageio.h>

#include "io/image.hpp"

namespace umbra::synth {

std::array<float, 256> make_byte_values() {
  std::array<std::uint8_t, 256> bytes{};
  for (int i = 0; i < 256; ++i) bytes[i] = std::uint8_t(i);
  std::array<float, 256> values{};
  OIIO::convert_pixel_values(OIIO::TypeDesc::UINT8, bytes.data(), OIIO::TypeDesc::FLOAT, values.data(), 256);
  return values;
}

Image<float> SourceImage::to_float() const {
  if (!holds_bytes()) return floats;
  auto out = Image<float>::unfilled(width, height, channels);
  const auto& table = kByteValues;
  for (std::size_t i = 0; i < bytes.pixels.size(); ++i) out.pixels[i] = table[bytes.pixels[i]];
  return out;
}

SourceImage read_source_image(const std::string& path) {
  if (io::is_8bit(path)) return SourceImage(io::read_image_u8(path));
  return SourceImage(io::read_image_float(path));
}

}  // namespace umbra::synth
