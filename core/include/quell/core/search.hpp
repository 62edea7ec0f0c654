#pragma once
/// One-dimensional searches shared by the stages (one implementation of each).

#include <cmath>

namespace quell {

/// Golden-section search for a minimum of a unimodal f on [lo, hi], stopping when the bracket
/// is below rel_tol times its midpoint (or after 200 steps). Returns the best point found.
template <class F>
double golden_section_min(F f, double lo, double hi, double rel_tol) {
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = lo, b = hi;
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = f(c), fd = f(d);
  for (int it = 0; it < 200 && (b - a) > rel_tol * std::abs(0.5 * (a + b)); ++it) {
    if (fc <= fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - g * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + g * (b - a);
      fd = f(d);
    }
  }
  return fc <= fd ? c : d;
}

}  // namespace quell
