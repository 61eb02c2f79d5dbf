#pragma once
// How close a rendered image is to a real one: normalised cross-correlation of their luminance and PSNR over
// all channels, on the pixels a mask selects. The PSNR's peak is 1 for images on a 0..1 scale, else the real
// image's largest value there (satellite radiances).
#include <cstdint>

#include "io/image.hpp"

namespace umbra::synth {

struct Agreement {
  double ncc = 0;
  double psnr_db = 0;
  double peak = 1;
  double rmse = 0;
  std::size_t pixels = 0;
};

// `b` is the real image. Pixels where `use` is non-zero and both images are finite. Throws umbra::Error when sizes or channels
// differ, or fewer than 2 pixels are left.
Agreement compare_images(const io::Image<float>& a, const io::Image<float>& b, const io::Image<std::uint8_t>& use);

}  // namespace umbra::synth
