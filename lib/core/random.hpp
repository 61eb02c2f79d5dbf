#pragma once
// Reproducible random numbers for simulated errors: the same seed gives the same errors on every machine and
// compiler (mt19937_64's sequence is fixed by the C++ standard; its distributions are not, so the normal
// deviates are made here, by Box-Muller).
#include <cmath>
#include <cstdint>
#include <random>

namespace umbra {

class NormalDeviates {
 public:
  explicit NormalDeviates(std::uint64_t seed) : engine_(seed) {}
  double next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = 0;
    while (u1 <= 0) u1 = uniform();
    const double u2 = uniform(), radius = std::sqrt(-2 * std::log(u1)), angle = 2 * M_PI * u2;
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }
  double uniform() { return double(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)

 private:
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace umbra
