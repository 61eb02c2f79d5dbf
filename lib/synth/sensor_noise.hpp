#pragma once
// A detector's noise on a rendered image (seed §4.1's "sensor noise"): read noise of a fixed sigma and shot noise
// whose variance grows with the signal (gain × value, in the image's units: 1/gain is the electrons per unit),
// Gaussian, reproducible from a seed on every machine (core/random.hpp), the same whatever the thread count.
#include <cstdint>
#include <string>

#include "core/image.hpp"

namespace umbra::synth {

struct SensorNoise {
  double read_sigma = 0;  // image units
  double shot_gain = 0;   // variance per unit of signal
  std::uint64_t seed = 1;
  bool active() const { return read_sigma > 0 || shot_gain > 0; }
};

// Adds the noise to every channel; values stay >= 0 (no negative light). `stream`: a name that makes the noise of
// each image of a sequence its own (the view's name).
void add_sensor_noise(Image<float>& image, const SensorNoise& noise, const std::string& stream);

}  // namespace umbra::synth
