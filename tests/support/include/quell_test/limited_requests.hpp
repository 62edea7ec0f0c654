#pragma once
// Seeded random limited negative requests, as the limited fast path's cross-checks draw them:
// a family (ZV, ZVD, EI), P in [1, 3], zeta in [0, 0.1], and a limit at 3..10 times a 1 Hz mode
// set to a share (0.3..0.9) of what the unlimited shaper leaves there, so it binds; with
// `second_limits`, a quarter of the requests carry a second such limit.

#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "quell/shaping/analysis.hpp"
#include "quell/shaping/negative.hpp"

namespace quell_test {

struct LimitedRequest {
  quell::shaping::NegativeKind kind = quell::shaping::NegativeKind::kZv;
  double peak = 1.0, zeta = 0.0;
  quell::shaping::NegativeSolution free;  ///< the unlimited shaper
  std::vector<quell::shaping::ModeLimit> limits;
};

class LimitedRequests {
 public:
  LimitedRequests(unsigned seed, bool second_limits) : rng_(seed), second_(second_limits) {}

  // The next request (the draws in a fixed order: kind, P, zeta, ratio, share, and with
  // second limits whether there is one, its ratio and share).
  LimitedRequest next() {
    LimitedRequest r;
    r.kind = static_cast<quell::shaping::NegativeKind>(kind_(rng_));
    r.peak = peak_(rng_);
    r.zeta = zeta_(rng_);
    const double ratio = ratio_(rng_), share = share_(rng_);
    bool two = false;
    double ratio2 = 0.0, share2 = 0.0;
    if (second_) {
      two = second_draw_(rng_) == 0;
      ratio2 = ratio_(rng_);
      share2 = share_(rng_);
    }
    auto free = quell::shaping::solve_negative(r.kind, 1.0, r.zeta, r.peak, 0.05);
    EXPECT_TRUE(free.has_value()) << free.error().reason;
    if (!free) return r;
    r.free = *free;
    auto left = [&](double at) {
      return quell::shaping::residual_vibration(r.free.sequence, at, 0.0);
    };
    r.limits.push_back({ratio, 0.0, share * left(ratio)});
    if (two) r.limits.push_back({ratio2, 0.0, share2 * left(ratio2)});
    return r;
  }

 private:
  std::mt19937 rng_;
  bool second_;
  std::uniform_real_distribution<double> peak_{1.0, 3.0}, zeta_{0.0, 0.1}, ratio_{3.0, 10.0},
      share_{0.3, 0.9};
  std::uniform_int_distribution<int> kind_{0, 2}, second_draw_{0, 3};
};

}  // namespace quell_test
