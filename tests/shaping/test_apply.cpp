#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "quell/shaping/apply.hpp"
#include "quell/shaping/closed_form.hpp"

using namespace quell::shaping;
using quell::Signal;

TEST(Apply, ShapedStepEndsAtTheSameValue) {
  Signal step{0.0, 1e-3, std::vector<double>(100, 1.0)};
  step.values[0] = 0.0;
  for (const ImpulseSequence& s :
       {zv(3.0, 0.1), zvd(1.7, 0.0), ei3_undamped(2.3, 0.05), mzv(5.0, 0.2)}) {
    const Signal out = apply(s, step);
    EXPECT_EQ(out.size(),
              step.size() + static_cast<std::size_t>(std::ceil(s.last_time_s() / 1e-3 - 1e-9)));
    EXPECT_NEAR(out.values.back(), 1.0, 1e-14);
    EXPECT_NEAR(out.values.front(), 0.0, 1e-14);
  }
}

TEST(Apply, ExactForImpulsesBetweenSamplesOnPiecewiseLinearCommands) {
  // A ramp then hold; impulses at arbitrary (off-grid) times. The linear interpolation makes
  // the result exact at every sample: out(t) = sum A_i u(t - t_i) with u known in closed form.
  const double dt = 0.01;
  Signal u{0.0, dt, {}};
  for (int k = 0; k <= 200; ++k) u.values.push_back(std::min(1.0, k * dt / 1.5));
  auto exact_u = [](double t) { return t <= 0 ? 0.0 : std::min(1.0, t / 1.5); };
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> td(0.0, 0.9), ad(0.1, 1.0);
  std::vector<Impulse> imps{{0.0, 0.3}};
  for (int i = 0; i < 4; ++i) imps.push_back({td(rng), ad(rng)});
  const ImpulseSequence s(imps);
  const Signal out = apply(s, u);
  for (std::size_t k = 0; k < out.size(); ++k) {
    double expect = 0;
    for (const Impulse& imp : s.impulses())
      expect += imp.amplitude * exact_u(out.time_s(k) - imp.time_s);
    ASSERT_NEAR(out.values[k], expect, 1e-12) << "sample " << k;
  }
}

TEST(Apply, IdentityReturnsTheCommand) {
  Signal u{0.5, 0.1, {1.0, 2.0, 4.0}};
  const Signal out = apply(ImpulseSequence(), u);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out.values, u.values);
  EXPECT_EQ(out.t0_s, 0.5);
}

TEST(Apply, RejectsBadCommand) {
  Signal u{0.0, -0.1, {1.0}};
  EXPECT_THROW((void)apply(ImpulseSequence(), u), std::invalid_argument);
}
