#pragma once
// A source's pixels as its file stores them: an 8-bit photo stays bytes, a quarter of float RGB's memory (the
// 11 Sceaux photos: 0.2 GB instead of 0.8 GB) and no conversion on loading; anything else (pseudo-albedo,
// radiances, 16-bit) is float. Either reads as float, a byte b as exactly the value OpenImageIO gives it when
// it reads the file as float, so a render is the same to the bit whichever way its sources are held.
#include <array>
#include <cstdint>

#include "core/image.hpp"

namespace umbra::synth {

std::array<float, 256> make_byte_values();  // OpenImageIO's own conversion of 0..255 to float
inline const std::array<float, 256> kByteValues = make_byte_values();

struct SourceImage {
  int width = 0, height = 0, channels = 1;
  Image<float> floats;         // the pixels, unless they are bytes
  Image<std::uint8_t> bytes;   // the pixels of an 8-bit file

  SourceImage() = default;
  SourceImage(Image<float> values)  // NOLINT(google-explicit-constructor): a float image is a source's pixels
      : width(values.width), height(values.height), channels(values.channels), floats(std::move(values)) {}
  explicit SourceImage(Image<std::uint8_t> stored)
      : width(stored.width), height(stored.height), channels(stored.channels), bytes(std::move(stored)) {}

  bool holds_bytes() const { return !bytes.pixels.empty(); }
  float at(int x, int y, int c = 0) const {
    return holds_bytes() ? kByteValues[bytes.at(x, y, c)] : floats.at(x, y, c);
  }
  Image<float> to_float() const;  // a copy as float (what an interface that takes float images needs)
};

// Reads an image file for mapping: 8-bit files as bytes, any other as float (io::read_image_float's values).
SourceImage read_source_image(const std::string& path);

}  // namespace umbra::synth
