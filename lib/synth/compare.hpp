#pragma once
// How close a rendered image is to a real one: normalised cross-correlation of their luminance and PSNR over
// all channels, on the pixels a mask selects. The PSNR's peak is the real image's own range: for integer data
// read to 0..1 (container_bits 8, 16, 32), the smallest 2^k - 1 (k >= 8) that holds its largest value, so a
// 12-bit image in 16-bit words peaks at 4095, not 65535; for float data 1, or the largest value where that is
// more (satellite radiances).
#include <cstdint>

#include "core/image.hpp"

namespace umbra::synth {

struct Agreement {
  double ncc = 0;
  double psnr_db = 0;
  double peak = 1;   // in the image's 0..1 scale
  int peak_bits = 0;  // integer data: the k of 2^k - 1 (0 for float data)
  double rmse = 0;
  std::size_t pixels = 0;
};

// `b` is the real image. Pixels where `use` is non-zero and both images are finite. Throws umbra::Error when sizes or channels
// differ, or fewer than 2 pixels are left.
Agreement compare_images(const Image<float>& a, const Image<float>& b, const Image<std::uint8_t>& use,
                         int container_bits = 0);

// The peak above from the real image's largest value (0..1 scale) and its container's bits (0: float).
struct DataPeak {
  double peak;
  int bits;
};
DataPeak data_peak(double largest, int container_bits);

// Where the render must move to best match the real image: the luminance NCC of render(x, y) against
// real(x + dx, y + dy) over integer shifts within ±radius, the peak refined by a parabola on each axis. A render
// textured from other photos through the mesh carries the mesh's and the cameras' errors: a shift away from zero
// is a registration error measured on the images themselves, shading included.
struct ShiftSearch {
  double best_dx = 0, best_dy = 0;
  double ncc_at_zero = 0, ncc_at_best = 0;
  int radius = 0;
};
ShiftSearch best_shift(const Image<float>& rendered, const Image<float>& real, const Image<std::uint8_t>& use,
                       int radius = 3);

}  // namespace umbra::synth
