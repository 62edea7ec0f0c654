#include <cmath>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "quell/core/units.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/closed_form.hpp"

using namespace quell::shaping;
using ::testing::HasSubstr;

namespace {
// Largest residual on a fine grid of ratios in [lo, hi] around f.
double max_residual(const ImpulseSequence& s, double f, double zeta, double lo, double hi) {
  double m = 0;
  for (int k = 0; k <= 4000; ++k)
    m = std::max(m, residual_vibration(s, f * (lo + (hi - lo) * k / 4000.0), zeta));
  return m;
}
double d_residual_df(const ImpulseSequence& s, double f, double zeta) {
  const double h = 1e-5 * f;
  return (residual_vibration(s, f + h, zeta) - residual_vibration(s, f - h, zeta)) / (2 * h);
}
}  // namespace

TEST(ZvFamily, DampedAmplitudesFollowTheExactFormula) {
  // ZV, ZVD at f = 2 Hz, zeta = 0.05: K = exp(-zeta pi / sqrt(1 - zeta^2)) (Singer & Seering 1990).
  const double z = 0.05;
  const double k = std::exp(-z * quell::kPi / std::sqrt(1 - z * z));
  const double td = 1.0 / (2.0 * std::sqrt(1 - z * z));
  const ImpulseSequence a = zv(2.0, z);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_NEAR(a[0].amplitude, 1 / (1 + k), 1e-15);
  EXPECT_NEAR(a[1].amplitude, k / (1 + k), 1e-15);
  EXPECT_NEAR(a[1].time_s, td / 2, 1e-15);
  const ImpulseSequence b = zvd(2.0, z);
  ASSERT_EQ(b.size(), 3u);
  EXPECT_NEAR(b[0].amplitude, 0.2908, 5e-5);  // the JSON example
  EXPECT_NEAR(b[1].amplitude, 2 * k / ((1 + k) * (1 + k)), 1e-15);
  EXPECT_NEAR(b[2].amplitude, k * k / ((1 + k) * (1 + k)), 1e-15);
  EXPECT_NEAR(b.duration_s(), 0.5006, 5e-5);
  EXPECT_EQ(zvddd(1.0, 0.0).size(), 5u);
  EXPECT_NEAR(zvddd(1.0, 0.0)[2].amplitude, 6.0 / 16.0, 1e-15);
}

TEST(ZvFamily, PropertyZeroVibrationAndZeroDerivativesAtTheMode) {
  const unsigned seed = 7;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> fd(0.1, 200.0), zd(0.0, 0.6);
  for (int c = 0; c < 300; ++c) {
    const double f = fd(rng), z = zd(rng);
    SCOPED_TRACE("seed 7 case " + std::to_string(c) + " f=" + std::to_string(f) +
                 " zeta=" + std::to_string(z));
    for (int n = 0; n <= 3; ++n) {
      const ImpulseSequence s = zv_derivative(f, z, n);
      EXPECT_NEAR(s.gain(), 1.0, 1e-14);
      EXPECT_EQ(s[0].time_s, 0.0);
      EXPECT_LT(residual_vibration(s, f, z), 1e-12);
      if (n >= 1) {  // ZVD and beyond: zero slope of the residual at the mode
        EXPECT_LT(std::abs(d_residual_df(s, f, z)) * f, 1e-4);
      }
    }
    const ImpulseSequence m = mzv(f, z);
    EXPECT_NEAR(m.gain(), 1.0, 1e-14);
    EXPECT_LT(residual_vibration(m, f, z), 1e-12);
    EXPECT_NEAR(m.duration_s(), 0.75 / (f * std::sqrt(1 - z * z)), 1e-12);
  }
}

TEST(Mzv, HalfPeriodDecayIsTheFirmwareMistake) {
  // DIGEST §3: an MZV built with K = exp(-zeta pi / sqrt(1 - zeta^2)) leaves vibration.
  const double f = 1.0, z = 0.1;
  const double k_wrong = std::exp(-z * quell::kPi / std::sqrt(1 - z * z));
  const double td = 1.0 / (f * std::sqrt(1 - z * z));
  const double a1 = 1 - 1 / std::sqrt(2.0), a2 = std::sqrt(2.0) - 1;
  const double sum = a1 + a2 * k_wrong + a1 * k_wrong * k_wrong;
  ImpulseSequence wrong(
      {{0, a1 / sum}, {0.375 * td, a2 * k_wrong / sum}, {0.75 * td, a1 * k_wrong * k_wrong / sum}});
  EXPECT_GT(residual_vibration(wrong, f, z), 0.01);
  EXPECT_LT(residual_vibration(mzv(f, z), f, z), 1e-12);
}

TEST(EiClosedForms, HumpsSitAtTheVibrationLimit) {
  for (double v : {0.02, 0.05, 0.1, 0.2}) {
    SCOPED_TRACE("V = " + std::to_string(v));
    const ImpulseSequence e1 = ei_undamped(1.0, v);
    EXPECT_NEAR(residual_vibration(e1, 1.0, 0.0), v, 1e-14);
    auto b1 = insensitivity(e1, 1.0, 0.0, v);
    ASSERT_TRUE(b1);
    EXPECT_NEAR(max_residual(e1, 1.0, 0.0, b1->low, b1->high), v, 2e-9);  // edges carry 1e-9 slack
    const ImpulseSequence e2 = ei2_undamped(1.0, v);
    EXPECT_LT(residual_vibration(e2, 1.0, 0.0), 1e-14);
    auto b2 = insensitivity(e2, 1.0, 0.0, v);
    ASSERT_TRUE(b2);
    EXPECT_NEAR(max_residual(e2, 1.0, 0.0, b2->low, b2->high) / v, 1.0, 1e-6);  // humps of height V
    const ImpulseSequence e3 = ei3_undamped(1.0, v);
    EXPECT_NEAR(residual_vibration(e3, 1.0, 0.0), v, 1e-14);
    auto b3 = insensitivity(e3, 1.0, 0.0, v);
    ASSERT_TRUE(b3);
    EXPECT_NEAR(max_residual(e3, 1.0, 0.0, b3->low, b3->high) / v, 1.0, 1e-6);  // humps of height V
    EXPECT_GT(b3->width, b2->width);
    EXPECT_GT(b2->width, b1->width);
    EXPECT_NEAR(e3.duration_s(), 2.0, 1e-15);
    EXPECT_NEAR(e3.gain(), 1.0, 1e-15);
  }
}

TEST(EiClosedForms, PrintedEq29IsAnOcrError) {
  // DIGEST §3: x = {sqrt(2)[(1-V^2)^(1/2)+1]}^(1/3) as printed does not give a 2-hump shaper.
  const double v = 0.05;
  const double x = std::cbrt(std::sqrt(2.0) * (std::sqrt(1 - v * v) + 1));
  const double a1 = (3 * x * x + 2 * x + 3 * v * v) / (16 * x);
  ImpulseSequence printed({{0, a1}, {0.5, 0.5 - a1}, {1.0, 0.5 - a1}, {1.5, a1}});
  EXPECT_GT(max_residual(printed, 1.0, 0.0, 0.8, 1.2), 0.2);
}

TEST(EiFits, MeasuredErrorOfThePublishedFits) {
  // Eq. 22 at zeta = 0.1, V = 0.05: DIGEST says the fit's hump reaches about 5.07%.
  const ImpulseSequence e = ei_fit(1.0, 0.1, 0.05);
  const double hump = max_residual(e, 1.0, 0.1, 0.8, 1.2);
  EXPECT_GT(hump, 0.05);
  EXPECT_LT(hump, 0.052);
  // Eq. 30 with T4 = 1.5 Td: a usable two-hump shaper at zeta = 0.1 whose humps stay near 5%.
  const ImpulseSequence e2 = ei2_fit_v5(1.0, 0.1);
  EXPECT_NEAR(e2.duration_s(), 1.5 / std::sqrt(1 - 0.01), 1e-12);
  const double hump2 = max_residual(e2, 1.0, 0.1, 0.6, 1.4);
  EXPECT_LT(hump2, 0.07);
}

TEST(ClosedForms, RejectBadInputWithNamedParameter) {
  try {
    (void)zv(-3.0, 0.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "shaping::zv_derivative: frequency_hz = -3 Hz must be finite and > 0");
  }
  try {
    (void)ei_undamped(1.0, 1.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("vtol = 1 must be finite and in (0, 1)"));
  }
  EXPECT_THROW((void)mzv(1.0, 1.0), std::invalid_argument);
}
