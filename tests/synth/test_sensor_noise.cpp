#include <catch2/catch.hpp>
#include <cmath>

#include "core/error.hpp"
#include "synth/sensor_noise.hpp"

using namespace umbra;

TEST_CASE("sensor noise: the sigma asked for, signal-dependent shot noise, the same from a seed, its own per view",
          "[synth]") {
  Image<float> dark(400, 300, 1, 100), bright(400, 300, 1, 900);
  const synth::SensorNoise noise{5, 0.1, 7};
  auto sigma_of = [](const Image<float>& noisy, double mean) {
    double squares = 0;
    for (float v : noisy.pixels) squares += (v - mean) * (v - mean);
    return std::sqrt(squares / double(noisy.pixels.size()));
  };
  Image<float> a = dark, b = bright;
  synth::add_sensor_noise(a, noise, "view");
  synth::add_sensor_noise(b, noise, "view");
  CHECK(sigma_of(a, 100) == Approx(std::sqrt(25 + 10)).epsilon(0.01));  // 120 000 samples: 0.2% of sigma
  CHECK(sigma_of(b, 900) == Approx(std::sqrt(25 + 90)).epsilon(0.01));
  Image<float> again = dark, other = dark;
  synth::add_sensor_noise(again, noise, "view");
  synth::add_sensor_noise(other, noise, "other-view");
  CHECK(again.pixels == a.pixels);
  CHECK(other.pixels != a.pixels);
  Image<float> black(10, 10, 1, 0);
  synth::add_sensor_noise(black, {50, 0, 1}, "v");
  for (float v : black.pixels) CHECK(v >= 0);  // no negative light
  Image<float> untouched = dark;
  synth::add_sensor_noise(untouched, {}, "v");
  CHECK(untouched.pixels == dark.pixels);
  CHECK_THROWS_AS(synth::add_sensor_noise(untouched, {-1, 0, 1}, "v"), Error);
}
