#include "synth/sensor_noise.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/random.hpp"

namespace umbra::synth {

namespace {

// FNV-1a: a fixed hash (std::hash differs between standard libraries).
std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

}  // namespace

void add_sensor_noise(Image<float>& image, const SensorNoise& noise, const std::string& stream) {
  if (!(noise.read_sigma >= 0) || !(noise.shot_gain >= 0) || !std::isfinite(noise.read_sigma) || !std::isfinite(noise.shot_gain))
    throw Error("sensor noise: the read sigma and shot gain must be finite and >= 0");
  if (!noise.active()) return;
  const std::uint64_t base = noise.seed ^ fnv1a(stream);
  const std::size_t row = std::size_t(image.width) * std::size_t(image.channels);
  // One generator per row, seeded by the row: the same noise whatever the threads do.
  tbb::parallel_for(0, image.height, [&](int y) {
    NormalDeviates deviates(base + 0x9e3779b97f4a7c15ull * std::uint64_t(y + 1));
    float* values = image.pixels.data() + std::size_t(y) * row;
    for (std::size_t i = 0; i < row; ++i) {
      const double v = values[i];
      if (!std::isfinite(v)) continue;
      const double sigma = std::sqrt(noise.read_sigma * noise.read_sigma + noise.shot_gain * std::max(v, 0.0));
      values[i] = float(std::max(0.0, v + sigma * deviates.next()));
    }
  });
}

}  // namespace umbra::synth
