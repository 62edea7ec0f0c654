#pragma once
// Random paths of lines and arcs for seeded property tests.
// Needs quell::geometry (the including test links it).

#include <random>

#include "quell/core/units.hpp"
#include "quell/geometry/path.hpp"
#include "quell_test/geometry.hpp"
#include "quell_test/seeded.hpp"

namespace quell_test {

struct RandomPathOptions {
  int max_segments = 6;         // 1..max_segments segments
  double min_sweep_rad = 0.01;  // arcs sweep min_sweep_rad <= |sweep| <= 2 pi
};

// A start in [-1, 1]^2, then 1..o.max_segments segments, each a line or an arc with equal
// odds: lines of length 0.05..1 m in any direction, arcs of radius 0.05..1 m around a centre in
// any direction, turning either way. May self-intersect. Draws from rng in a fixed order, so a
// seed gives the same path every time.
inline quell::geometry::Path random_path(std::mt19937& rng, const RandomPathOptions& o) {
  using quell::kPi;
  using quell::kTwoPi;
  quell::geometry::PathBuilder b(quell::geometry::Point(uniform(rng, -1, 1), uniform(rng, -1, 1)));
  const int n = std::uniform_int_distribution<int>(1, o.max_segments)(rng);
  for (int k = 0; k < n; ++k) {
    const double len = uniform(rng, 0.05, 1.0);
    if (uniform(rng, 0, 1) < 0.5) {
      b.line_to(b.current() + len * unit(uniform(rng, -kPi, kPi)));
    } else {
      const double sweep =
          uniform(rng, o.min_sweep_rad, kTwoPi) * (uniform(rng, 0, 1) < 0.5 ? -1 : 1);
      b.arc(b.current() + len * unit(uniform(rng, -kPi, kPi)), sweep);
    }
  }
  return b.build();
}

}  // namespace quell_test
