#pragma once
// The minimum of a function of one variable on an interval by golden-section steps: bounded, with a convergence
// test on the interval's width (the light fit's a and the white level's profile).
#include <cmath>

namespace umbra {

struct GoldenSectionResult {
  double x = 0, value = 0;
  bool converged = false;  // the interval shrank below the tolerance within the steps allowed
};

template <class F>
GoldenSectionResult golden_section_minimum(const F& f, double lo, double hi, double tolerance, int max_steps) {
  const double ratio = (std::sqrt(5.0) - 1) / 2;
  double x1 = hi - ratio * (hi - lo), x2 = lo + ratio * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  GoldenSectionResult out;
  for (int step = 0; step < max_steps; ++step) {
    if (hi - lo < tolerance) {
      out.converged = true;
      break;
    }
    if (f1 < f2) {
      hi = x2, x2 = x1, f2 = f1;
      x1 = hi - ratio * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1, x1 = x2, f1 = f2;
      x2 = lo + ratio * (hi - lo);
      f2 = f(x2);
    }
  }
  out.converged = out.converged || hi - lo < tolerance;
  out.x = f1 < f2 ? x1 : x2;
  out.value = f1 < f2 ? f1 : f2;
  return out;
}

}  // namespace umbra
