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
    const ImpulseSequence ref = q == 1 ? ei_undamped(1.0, 0.05) : q == 2 ? ei2_undamped(1.0, 0.05) : ei3_undamped(1.0, 0.05);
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
    SCOPED_TRACE("seed 11 case " + std::to_string(c) + " humps " + std::to_string(q) + " zeta " + std::to_string(z) + " V " + std::to_string(v));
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
    for (int k = 0; k <= 500; ++k) EXPECT_LE(residual_vibration(s, f * (lo + (hi - lo) * k / 500.0), z), v * (1 + 1e-6));
  }
}

TEST(Design, SaysWhetherClosedFormOrSolver) {
  auto a = design(Family::kEi2, {{1.0, 0.0}, 0.05});
  ASSERT_TRUE(a);
  EXPECT_EQ(a->method, Method::kClosedForm);
  auto b = design(Family::kEi3, {{1.0, 0.1}, 0.05});
  ASSERT_TRUE(b) << b.error().reason;
  EXPECT_EQ(b->method, Method::kSolved);
  EXPECT_EQ(parse_family("zvddd"), Family::kZvddd);
  EXPECT_THROW(parse_family("zz"), std::invalid_argument);
  EXPECT_THROW((void)solve_hump_ei(4, 1.0, 0.0, 0.05), std::invalid_argument);
  EXPECT_THROW((void)design(Family::kEi, {{1.0, 0.0}, 0.0}), std::invalid_argument);
}
