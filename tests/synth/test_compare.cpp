// compare_images' PSNR in the data's own range: a 12-bit image in 16-bit words peaks at 4095, not 65535.
#include <catch2/catch.hpp>
#include <cmath>

#include "synth/compare.hpp"

using namespace umbra;

TEST_CASE("compare: the PSNR's peak is the data's own range", "[synth]") {
  CHECK(synth::data_peak(0.7, 8).peak == 1.0);              // an 8-bit photo: 255
  CHECK(synth::data_peak(0.7, 8).bits == 8);
  CHECK(synth::data_peak(3900.0 / 65535, 16).bits == 12);   // 12-bit data in 16-bit words: 4095
  CHECK(synth::data_peak(3900.0 / 65535, 16).peak == Approx(4095.0 / 65535).epsilon(1e-12));
  CHECK(synth::data_peak(4095.0 / 65535, 16).bits == 12);   // the largest 12-bit code is still 12 bits
  CHECK(synth::data_peak(4096.0 / 65535, 16).bits == 13);
  CHECK(synth::data_peak(50000.0 / 65535, 16).peak == 1.0);  // full 16-bit data
  CHECK(synth::data_peak(100.0 / 65535, 16).bits == 8);     // never below 8 bits
  CHECK(synth::data_peak(0.4, 0).peak == 1.0);              // float data on a 0..1 scale
  CHECK(synth::data_peak(2.5, 0).peak == 2.5);              // float radiances beyond it
  // A 12-bit image and a render 10 codes off everywhere: 20 log10(4095 / 10) dB, not 20 log10(65535 / 10).
  Image<float> real(64, 48, 1), render(64, 48, 1);
  const Image<std::uint8_t> use(64, 48, 1, 1);
  for (std::size_t i = 0; i < real.pixels.size(); ++i) {
    real.pixels[i] = float((200 + (i * 37) % 3700) / 65535.0);
    render.pixels[i] = real.pixels[i] + float(10 / 65535.0);
  }
  const auto a = synth::compare_images(render, real, use, 16);
  CHECK(a.peak_bits == 12);
  CHECK(a.psnr_db == Approx(20 * std::log10(4095.0 / 10)).epsilon(1e-4));
  CHECK(synth::compare_images(render, real, use, 0).psnr_db == Approx(20 * std::log10(65535.0 / 10)).epsilon(1e-4));
}
