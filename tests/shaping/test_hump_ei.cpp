#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "quell/shaping/analysis.hpp"
#include "quell/shaping/closed_form.hpp"
#include "quell/shaping/design.hpp"
#include "quell/shaping/hump_ei.hpp"

using namespace quell::shaping;

TEST(HumpEi, UndampedSolutionIsTheClosedForm) {
  for (int q = 1; q <= 3; ++q) {
    SCOPED_TRACE("humps " + std::to_string(q));
    auto sol = solve_hump_ei(q, 1.0, 0.0, 0.05);
    ASSERT_TRUE(sol) << sol.error().reason;
    const ImpulseSequence ref = q == 1   ? ei_undamped(1.0, 0.05)
                                : q == 2 ? ei2_undamped(1.0, 0.05)
                                         : ei3_undamped(1.0, 0.05);
    ASSERT_EQ(sol->sequence.size(), ref.size());
    for (std::size_t i = 0; i < ref.size(); ++i) {
      EXPECT_NEAR(sol->sequence[i].amplitude, ref[i].amplitude, 1e-10);
      EXPECT_NEAR(sol->sequence[i].time_s, ref[i].time_s, 1e-10);
    }
  }
}

TEST(HumpEi, DampedEiAtZeta01HasInsensitivityAbout047) {
  // Report, text after Eq. 23: V = 5%, zeta = 0.1 gives insensitivity 0.470.
  auto sol = solve_hump_ei(1, 1.0, 0.1, 0.05);
  ASSERT_TRUE(sol) << sol.error().reason;
  auto band = insensitivity(sol->sequence, 1.0, 0.1, 0.05);
  ASSERT_TRUE(band);
  EXPECT_NEAR(band->width, 0.47, 0.01);
  // The fit of Eq. 22 is close to the exact solution: amplitudes within 0.01, times within 1%.
  const ImpulseSequence fit = ei_fit(1.0, 0.1, 0.05);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(sol->sequence[i].amplitude, fit[i].amplitude, 0.01);
    EXPECT_NEAR(sol->sequence[i].time_s, fit[i].time_s, 0.01 * fit.duration_s());
  }
}

TEST(HumpEi, PropertyDampedSolutionsMeetEveryConstraint) {
  const unsigned seed = 11;
  std::mt19937 rng(seed);
  // Domain where this formulation has solutions (measured by bisection on zeta): Q = 3 with
  // V = 0.1 stops near zeta = 0.206, where its upper outer zero runs off to infinity.
  std::uniform_real_distribution<double> zd(0.0, 0.2), vd(0.02, 0.1), fd(0.5, 50.0);
  for (int c = 0; c < 30; ++c) {
    const int q = 1 + c % 3;
    const double z = zd(rng), v = vd(rng), f = fd(rng);
    SCOPED_TRACE("seed 11 case " + std::to_string(c) + " humps " + std::to_string(q) + " zeta " +
                 std::to_string(z) + " V " + std::to_string(v));
    auto sol = solve_hump_ei(q, f, z, v);
    ASSERT_TRUE(sol) << sol.error().reason;
    const ImpulseSequence& s = sol->sequence;
    EXPECT_NEAR(s.gain(), 1.0, 1e-12);
    EXPECT_EQ(s.size(), static_cast<std::size_t>(q + 2));
    EXPECT_EQ(s[0].time_s, 0.0);
    for (double r : sol->zero_ratios) EXPECT_LT(residual_vibration(s, r * f, z), 1e-9);
    for (double r : sol->hump_ratios) EXPECT_NEAR(residual_vibration(s, r * f, z), v, 1e-9);
    if (q % 2 == 1) {
      EXPECT_NEAR(residual_vibration(s, f, z), v, 1e-9);
    } else {
      EXPECT_LT(residual_vibration(s, f, z), 1e-9);
    }
    // Independent check: nowhere between the outer zeros does the residual exceed V.
    const double lo = sol->zero_ratios.front(), hi = sol->zero_ratios.back();
    for (int k = 0; k <= 500; ++k)
      EXPECT_LE(residual_vibration(s, f * (lo + (hi - lo) * k / 500.0), z), v * (1 + 1e-6));
  }
}

namespace {
ShaperSpec spec(double f, double zeta, double vtol) {
  ShaperSpec s;
  s.mode = {f, zeta};
  s.vtol = vtol;
  return s;
}
}  // namespace

TEST(Design, SaysWhetherClosedFormOrSolver) {
  auto a = design(Family::kEi2, spec(1.0, 0.0, 0.05));
  ASSERT_TRUE(a);
  EXPECT_EQ(a->method, Method::kClosedForm);
  auto b = design(Family::kEi3, spec(1.0, 0.1, 0.05));
  ASSERT_TRUE(b) << b.error().reason;
  EXPECT_EQ(b->method, Method::kSolved);
  EXPECT_EQ(parse_family("zvddd"), Family::kZvddd);
  EXPECT_THROW(parse_family("zz"), std::invalid_argument);
  EXPECT_THROW((void)solve_hump_ei(kMaxHumps + 1, 1.0, 0.0, 0.05), std::invalid_argument);
  EXPECT_THROW((void)design(Family::kEi, spec(1.0, 0.0, 0.0)), std::invalid_argument);
  ShaperSpec bad = spec(1.0, 0.0, 0.05);
  bad.humps = 2;
  EXPECT_THROW((void)design(Family::kZvd, bad), std::invalid_argument);  // humps is for ei only
  for (const ConstraintCheck& c : b->checks) EXPECT_LE(c.residual, 1e-9) << c.name;
  EXPECT_GE(b->checks.size(), 3u);
}

TEST(MultiHumpEi, EquirippleClosedFormMatchesTheOneToThreeHumpForms) {
  for (double v : {0.03, 0.05, 0.12}) {
    for (int q = 1; q <= 3; ++q) {
      const ImpulseSequence a = ei_multi_hump_undamped(1.0, v, q);
      const ImpulseSequence b = q == 1   ? ei_undamped(1.0, v)
                                : q == 2 ? ei2_undamped(1.0, v)
                                         : ei3_undamped(1.0, v);
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t i = 0; i < a.size(); ++i)
        EXPECT_NEAR(a[i].amplitude, b[i].amplitude, 1e-12) << "Q " << q;
    }
  }
}

TEST(MultiHumpEi, AnyNumberOfHumpsUndampedAndDamped) {
  // Q humps, all of height V, insensitivity growing with Q; the damped ones solved.
  double last = 0.0;
  for (int q = 1; q <= 8; ++q) {
    SCOPED_TRACE("Q " + std::to_string(q));
    const ImpulseSequence s = ei_multi_hump_undamped(2.0, 0.05, q);
    EXPECT_EQ(s.size(), static_cast<std::size_t>(q + 2));
    EXPECT_NEAR(s.duration_s(), 0.5 * (q + 1) / 2.0, 1e-12);
    auto band = insensitivity(s, 2.0, 0.0, 0.05);
    ASSERT_TRUE(band);
    EXPECT_GT(band->width, last);
    last = band->width;
    double peak = 0;
    for (int k = 0; k <= 4000; ++k)
      peak = std::max(peak, residual_vibration(
                                s, 2.0 * (band->low + (band->high - band->low) * k / 4000.0), 0.0));
    EXPECT_NEAR(peak, 0.05, 2e-9);
    ShaperSpec sp = spec(2.0, 0.08, 0.05);
    sp.humps = q;
    auto d = design(Family::kEi, sp);
    ASSERT_TRUE(d) << d.error().reason;
    EXPECT_EQ(d->method, Method::kSolved);
    EXPECT_EQ(d->sequence.size(), static_cast<std::size_t>(q + 2));
  }
}

TEST(MultiHumpEi, FeaturesAreTheZerosAndHumpsOfTheCurve) {
  for (int q = 1; q <= 7; ++q) {
    SCOPED_TRACE("Q " + std::to_string(q));
    const ImpulseSequence s = ei_multi_hump_undamped(1.0, 0.08, q);
    const HumpFeatures f = ei_multi_hump_features(0.08, q);
    ASSERT_EQ(f.lower.size(), static_cast<std::size_t>(q));
    for (std::size_t j = 0; j < f.lower.size(); ++j) {
      const double r = f.lower[j];
      if (j > 0) {
        EXPECT_LT(r, f.lower[j - 1]);
      }
      EXPECT_EQ(f.lower_is_zero[j],
                (q % 2 == 1) == (j % 2 == 0));  // alternate; zero first for odd Q
      for (double rr : {r, 2.0 - r}) {
        if (f.lower_is_zero[j]) {
          EXPECT_LT(residual_vibration(s, rr, 0.0), 1e-12);
        } else {
          EXPECT_NEAR(residual_vibration(s, rr, 0.0), 0.08, 1e-12);
          EXPECT_NEAR(residual_slope(s, rr, 0.0), 0.0, 1e-10);
        }
      }
    }
  }
}
