#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "quell/shaping/analysis.hpp"
#include "quell/shaping/closed_form.hpp"
#include "quell/shaping/design.hpp"
#include "quell/shaping/multi_mode.hpp"

using namespace quell::shaping;

namespace {
double vector_derivative_magnitude(const ImpulseSequence& s, double f, double zeta) {
  // |sum A_i t_i exp(zeta w t_i) exp(i w_d t_i)|: zero when the vibration's frequency derivative
  // is.
  const double w = 2 * 3.141592653589793 * f, wd = w * std::sqrt(1 - zeta * zeta),
               tn = s.last_time_s();
  double c = 0, sn = 0;
  for (const Impulse& i : s.impulses()) {
    const double e = i.amplitude * i.time_s * std::exp(-zeta * w * (tn - i.time_s));
    c += e * std::cos(wd * i.time_s);
    sn += e * std::sin(wd * i.time_s);
  }
  return std::hypot(c, sn);
}
}  // namespace

TEST(TwoMode, UndampedClosedFormsMeetTheirConstraints) {
  for (double r : {1.2, 1.5, 2.25, 2.9}) {
    SCOPED_TRACE("r " + std::to_string(r));
    const ImpulseSequence s5 = two_mode_zvd_undamped(1.0, r);
    EXPECT_NEAR(s5.gain(), 1.0, 1e-14);
    EXPECT_NEAR(s5.duration_s(), 4.0 / (1.0 + r), 1e-14);  // Eq. 12
    for (double f : {1.0, r}) {
      EXPECT_LT(residual_vibration(s5, f, 0.0), 1e-13);
      EXPECT_LT(vector_derivative_magnitude(s5, f, 0.0), 1e-13);
    }
    for (const Impulse& i : s5.impulses()) EXPECT_GT(i.amplitude, 0.0);
    const ImpulseSequence s3 = two_mode_zv_undamped(1.0, r);
    EXPECT_NEAR(s3.duration_s(), 2.0 / (1.0 + r), 1e-14);
    for (double f : {1.0, r}) EXPECT_LT(residual_vibration(s3, f, 0.0), 1e-13);
  }
  // Eq. 13: saving over the convolved ZVDs is ((r - 1) / (r + 1))^2 ... of the convolved length.
  const double r = 2.0, conv = 1.0 / 1.0 + 1.0 / r, direct = 4.0 / (1.0 + r);
  EXPECT_NEAR((conv - direct) / conv, std::pow((r - 1) / (r + 1), 2), 1e-12);
  // r > 3: the symmetric solution has negative impulses (report) and the solver refuses it.
  const ImpulseSequence neg = two_mode_zvd_undamped(1.0, 3.5);
  EXPECT_LT(neg[1].amplitude, 0.0);
  EXPECT_FALSE(solve_two_mode_direct({1.0, 0.0}, {3.5, 0.0}, 1));
}

TEST(TwoMode, ReportInsensitivitiesForOneAndTwoPointTwoFiveHz) {
  // "A five-impulse sequence for 1.0 Hz and 2.25 Hz has insensitivity of +-17% around the
  // lower mode and +-8% for the high mode" (5% level).
  const ImpulseSequence s = two_mode_zvd_undamped(1.0, 2.25);
  auto lo = insensitivity(s, 1.0, 0.0, 0.05), hi = insensitivity(s, 2.25, 0.0, 0.05);
  ASSERT_TRUE(lo && hi);
  EXPECT_NEAR(lo->width / 2, 0.17, 0.005);
  EXPECT_NEAR(hi->width / 2, 0.08, 0.005);
}

TEST(TwoMode, DampedDirectSolutionsAndTheEq14Fit) {
  const unsigned seed = 31;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> rd(1.15, 2.9), zd(0.0, 0.15), fd(0.5, 20.0);
  for (int c = 0; c < 40; ++c) {
    const double f1 = fd(rng), r = rd(rng), z1 = zd(rng), z2 = zd(rng);
    SCOPED_TRACE("seed 31 case " + std::to_string(c) + " r " + std::to_string(r) + " z " +
                 std::to_string(z1) + "," + std::to_string(z2));
    for (int d : {0, 1}) {
      auto sol = solve_two_mode_direct({f1, z1}, {r * f1, z2}, d);
      ASSERT_TRUE(sol) << sol.error().reason;
      const ImpulseSequence& s = sol->sequence;
      EXPECT_EQ(s.size(), d == 1 ? 5u : 3u);
      EXPECT_NEAR(s.gain(), 1.0, 1e-12);
      EXPECT_EQ(s[0].time_s, 0.0);
      EXPECT_LT(residual_vibration(s, f1, z1), 1e-9);
      EXPECT_LT(residual_vibration(s, r * f1, z2), 1e-9);
      if (d == 1) {
        EXPECT_LT(vector_derivative_magnitude(s, f1, z1) * f1, 1e-9);
        EXPECT_LT(vector_derivative_magnitude(s, r * f1, z2) * f1, 1e-9);
        // Shorter than the convolution of the two single-mode ZVDs.
        ShaperSpec sp;
        auto conv = design(Family::kZvd, {{f1, z1}, {r * f1, z2}}, MultiMode::kConvolve, sp);
        ASSERT_TRUE(conv);
        EXPECT_LT(s.duration_s(), conv->sequence.duration_s());
      }
    }
  }
  // Eq. 14 is a fit: at r = 2.25, zeta = 0.05 its times are within 1% of the length of the
  // exact solution and its amplitudes within 0.02.
  auto exact = solve_two_mode_direct({1.0, 0.05}, {2.25, 0.05}, 1);
  ASSERT_TRUE(exact);
  const ImpulseSequence fit = two_mode_zvd_fit({1.0, 0.05}, {2.25, 0.05});
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_NEAR(fit[i].time_s, exact->sequence[i].time_s, 0.01 * exact->sequence.duration_s());
    EXPECT_NEAR(fit[i].amplitude, exact->sequence[i].amplitude, 0.02);
  }
}

TEST(MultiModeDesign, ConvolveAndDirectThroughDesign) {
  ShaperSpec sp;
  sp.vtol = 0.05;
  auto conv =
      design(Family::kEi, {{1.0, 0.02}, {3.0, 0.05}, {7.0, 0.01}}, MultiMode::kConvolve, sp);
  ASSERT_TRUE(conv) << conv.error().reason;
  EXPECT_EQ(conv->modes.size(), 3u);
  for (const auto& m : conv->modes)
    EXPECT_LE(residual_vibration(conv->sequence, m.frequency_hz, m.zeta), 0.05 + 1e-9);
  for (const auto& c : conv->checks) EXPECT_LE(c.residual, 1e-9) << c.name;
  auto direct = design(Family::kZvd, {{1.0, 0.0}, {2.25, 0.0}}, MultiMode::kDirect, sp);
  ASSERT_TRUE(direct);
  EXPECT_EQ(direct->method, Method::kClosedForm);
  EXPECT_THROW((void)design(Family::kEi, {{1.0, 0.0}, {2.0, 0.0}}, MultiMode::kDirect, sp),
               std::invalid_argument);
  EXPECT_THROW(
      (void)design(Family::kZv, {{1.0, 0.0}, {2.0, 0.0}, {2.0, 0.1}}, MultiMode::kDirect, sp),
      std::invalid_argument);  // two modes at one frequency
  EXPECT_THROW((void)design(Family::kZv, std::vector<Mode>{}, MultiMode::kConvolve, sp),
               std::invalid_argument);
  EXPECT_THROW(parse_multi_mode("both"), std::invalid_argument);
}

TEST(MultiModeDirect, ThreeAndFourModesSolvedTogetherAreShorterThanConvolution) {
  // 2m + 1 impulses meet zero vibration and zero derivative at every mode (independent check:
  // analysis), with positive amplitudes, and are shorter than the convolved ZVDs.
  const std::vector<std::vector<Mode>> cases{{{1.0, 0.0}, {2.3, 0.0}, {3.7, 0.0}},
                                             {{1.0, 0.05}, {2.3, 0.02}, {3.7, 0.01}},
                                             {{2.0, 0.03}, {2.9, 0.03}, {4.1, 0.02}, {6.0, 0.01}}};
  for (const auto& modes : cases) {
    for (const int d : {0, 1}) {
      auto sol = solve_multi_mode_direct(modes, d);
      ASSERT_TRUE(sol.has_value()) << sol.error().reason;
      EXPECT_EQ(sol->sequence.size(), d == 1 ? 2 * modes.size() + 1 : modes.size() + 1);
      double conv = 0.0;
      for (const Mode& m : modes) {
        EXPECT_LE(residual_vibration(sol->sequence, m.frequency_hz, m.zeta), 1e-9);
        if (d == 1) {
          EXPECT_LE(vibration_derivative(sol->sequence, m.frequency_hz, m.zeta, 1), 1e-9);
        }
        conv += d == 1 ? zvd(m.frequency_hz, m.zeta).duration_s()
                       : zv(m.frequency_hz, m.zeta).duration_s();
      }
      for (const auto& i : sol->sequence.impulses()) EXPECT_GT(i.amplitude, 0.0);
      EXPECT_NEAR(sol->sequence.gain(), 1.0, 1e-12);
      EXPECT_LT(sol->sequence.duration_s(), conv);
    }
  }
  // Two modes: the same as the two-mode solver (the report's symmetric sequence).
  auto two = solve_multi_mode_direct({{1.0, 0.0}, {2.25, 0.0}}, 1);
  ASSERT_TRUE(two.has_value());
  EXPECT_NEAR(two->sequence.duration_s(), 4.0 / 3.25, 1e-12);
}
