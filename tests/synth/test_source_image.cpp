// Sources hold 8-bit photos as bytes: the values they read must be those of the file read as float, to the bit,
// so that a render does not depend on how its sources are held.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>

#include "../test_data.hpp"
#include "io/image.hpp"
#include "synth/source_image.hpp"

using namespace umbra;

namespace {
bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }
}  // namespace

TEST_CASE("source images: an 8-bit file is held as bytes and reads as the file read as float, to the bit", "[synth]") {
  const auto dir = scratch_dir("source-image");
  Image<std::uint8_t> every_value(16, 16, 3, 0);
  for (std::size_t i = 0; i < every_value.pixels.size(); ++i) every_value.pixels[i] = std::uint8_t((i * 7) % 256);
  const std::string png = (dir / "bytes.png").string();
  io::write_image(png, every_value);
  const synth::SourceImage held = synth::read_source_image(png);
  REQUIRE(held.holds_bytes());
  CHECK(held.floats.pixels.empty());
  CHECK(held.bytes.pixels.size() == every_value.pixels.size());
  const Image<float> as_float = io::read_image_float(png);
  std::size_t differ = 0;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x)
      for (int c = 0; c < 3; ++c) differ += !same_bits(held.at(x, y, c), as_float.at(x, y, c));
  CHECK(differ == 0);
  const Image<float> converted = held.to_float();
  CHECK(std::memcmp(converted.pixels.data(), as_float.pixels.data(), converted.pixels.size() * sizeof(float)) == 0);

  // Anything else stays float: a float TIFF (pseudo-albedo, radiances) is held as it is.
  Image<float> values(4, 3, 1, 0.25f);
  values.at(1, 2) = 1.75f;
  const std::string tif = (dir / "values.tif").string();
  io::write_image(tif, values);
  const synth::SourceImage floats = synth::read_source_image(tif);
  CHECK_FALSE(floats.holds_bytes());
  CHECK(floats.at(1, 2) == 1.75f);
  CHECK(floats.width == 4);
  CHECK(floats.height == 3);
}

TEST_CASE("source images: a real JPEG photo reads the same as bytes and as float", "[synth]") {
  REQUIRE_DATA("sceaux/images/100_7100.JPG");
  const std::string photo = data_path("sceaux/images/100_7100.JPG");
  const synth::SourceImage held = synth::read_source_image(photo);
  REQUIRE(held.holds_bytes());
  const Image<float> as_float = io::read_image_float(photo);
  REQUIRE(held.bytes.pixels.size() == as_float.pixels.size());
  std::size_t differ = 0;
  for (int y = 0; y < held.height; y += 7)
    for (int x = 0; x < held.width; x += 5)
      for (int c = 0; c < 3; ++c) differ += !same_bits(held.at(x, y, c), as_float.at(x, y, c));
  CHECK(differ == 0);
}
