#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "quell/core/units.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/design.hpp"
#include "quell/shaping/negative.hpp"

using namespace quell::shaping;

namespace {
ShaperSpec spec(double f, double zeta, double peak, double vtol = 0.05) {
  ShaperSpec s;
  s.mode = {f, zeta};
  s.peak = peak;
  s.vtol = vtol;
  return s;
}
double width5(const ImpulseSequence& s, double f, double zeta) {
  auto b = insensitivity(s, f, zeta, 0.05);
  return b ? b->width : -1.0;
}
}  // namespace

TEST(NegativeZv, UndampedAnalyticSolutionEq6) {
  // Report: length 0.29 T at P = 1; 5% insensitivity about 0.055 (text before FIG. 15);
  // the length drops by 0.116 T from P = 1 to 3 and by 0.037 T from 3 to 5.
  const ImpulseSequence p1 = negative_zv_undamped(1.0, 1.0);
  EXPECT_NEAR(p1.duration_s(), 0.29, 0.005);
  EXPECT_LT(residual_vibration(p1, 1.0, 0.0), 1e-14);
  EXPECT_NEAR(width5(p1, 1.0, 0.0), 0.055, 0.002);
  const double l3 = negative_zv_undamped(1.0, 3.0).duration_s(),
               l5 = negative_zv_undamped(1.0, 5.0).duration_s();
  EXPECT_NEAR(p1.duration_s() - l3, 0.116, 0.001);
  EXPECT_NEAR(l3 - l5, 0.037, 0.001);
  EXPECT_EQ(p1[1].amplitude, -2.0);
  EXPECT_EQ(p1[2].amplitude, 2.0);
  EXPECT_THROW((void)negative_zv_undamped(1.0, 0.4), std::invalid_argument);
}

TEST(NegativeShapers, SolverReproducesTables1To4) {
  // The tables are the report's curve fits to GAMS solutions; the solver matches them to the
  // fits' own accuracy: max |t_solver - t_table| / T_d measured 3.3e-4 for Tables 1-3 (Table 2,
  // P = 1, t5 with its quadratic sign corrected; see negative.cpp) and 5.7e-4 for Table 4,
  // over zeta in [0, 0.2].
  for (NegativeKind kind : {NegativeKind::kZv, NegativeKind::kZvd, NegativeKind::kEi}) {
    for (double vtol : {0.05, 0.10}) {
      if (kind != NegativeKind::kEi && vtol != 0.05) continue;
      for (double p : {1.0, 2.0, 3.0}) {
        for (double z : {0.0, 0.05, 0.1, 0.15, 0.2}) {
          SCOPED_TRACE("kind " + std::to_string(static_cast<int>(kind)) + " V " +
                       std::to_string(vtol) + " P " + std::to_string(p) + " zeta " +
                       std::to_string(z));
          auto sol = solve_negative(kind, 1.3, z, p, vtol);
          ASSERT_TRUE(sol) << sol.error().reason;
          const auto fit = negative_table_fit(kind, 1.3, z, p, vtol);
          ASSERT_TRUE(fit.has_value());
          const double td = quell::damped_period_s(1.3, z);
          ASSERT_EQ(sol->sequence.size(), fit->size());
          for (std::size_t i = 0; i < fit->size(); ++i) {
            EXPECT_NEAR(sol->sequence[i].time_s / td, (*fit)[i].time_s / td,
                        vtol == 0.05 ? 4e-4 : 7e-4)
                << "t" << i + 1;
            EXPECT_EQ(sol->sequence[i].amplitude, (*fit)[i].amplitude);
          }
        }
      }
    }
  }
}

TEST(NegativeShapers, PublishedInsensitivities) {
  // Report: negative ZVD P = 1: 0.253 ("factor of 4.6 more than the negative ZV");
  // negative EI V = 5%: P = 1 0.352, P = 3 0.333 (text after Table 4).
  EXPECT_NEAR(width5(solve_negative(NegativeKind::kZvd, 1.0, 0.0, 1.0)->sequence, 1.0, 0.0), 0.253,
              0.001);
  EXPECT_NEAR(width5(solve_negative(NegativeKind::kEi, 1.0, 0.0, 1.0)->sequence, 1.0, 0.0), 0.352,
              0.001);
  EXPECT_NEAR(width5(solve_negative(NegativeKind::kEi, 1.0, 0.0, 3.0)->sequence, 1.0, 0.0), 0.333,
              0.001);
  // "The length of the negative ZVD shaper is only 68% of the positive ZVD when P = 1."
  EXPECT_NEAR(solve_negative(NegativeKind::kZvd, 1.0, 0.0, 1.0)->sequence.duration_s() / 1.0, 0.68,
              0.005);
}

TEST(NegativeShapers, PropertyRandomPeaksAndDampingMeetEveryConstraint) {
  const unsigned seed = 99;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pd(1.0, 5.0), zd(0.0, 0.25), fd(0.3, 80.0), vd(0.02, 0.12);
  for (int c = 0; c < 60; ++c) {
    const Family fam = c % 3 == 0 ? Family::kNegZv : c % 3 == 1 ? Family::kNegZvd : Family::kNegEi;
    const double p = pd(rng), z = zd(rng), f = fd(rng), v = vd(rng);
    SCOPED_TRACE("seed 99 case " + std::to_string(c) + " " + std::string(to_string(fam)) + " P " +
                 std::to_string(p) + " zeta " + std::to_string(z) + " V " + std::to_string(v));
    auto s = design(fam, spec(f, z, p, v));
    ASSERT_TRUE(s) << s.error().reason;
    for (const ConstraintCheck& ch : s->checks) EXPECT_LE(ch.residual, 1e-9) << ch.name;
    // Partial sums stay within [-P, P]; amplitudes are the time-optimal pattern.
    double partial = 0;
    for (const Impulse& i : s->sequence.impulses()) {
      partial += i.amplitude;
      EXPECT_LE(partial, p * (1 + 1e-12));
      EXPECT_GE(partial, -p * (1 + 1e-12));
    }
    // Shorter than the positive shaper of the same constraints.
    const double positive = fam == Family::kNegZv ? 0.5 : 1.0;  // ZV, ZVD/EI lengths in T_d
    EXPECT_LT(s->sequence.duration_s() * f * std::sqrt(1 - z * z), positive);
  }
}

TEST(NegativeShapers, EiZerosLieOnEitherSideOfTheMode) {
  // Newton on the negative EI's equations can land where its two zeros coincide below the
  // mode (the two zero conditions then one): at P 2.8913, zeta 0.0242 both sat at 0.8748 and
  // V stayed 1.9 % at 1.1 f, no EI (the old solver did so at 60 of 12462 grid points of P 1-3,
  // zeta 0-0.1, V 5 and 10 %). Every answer now has a zero below the mode and one above, here
  // at 0.8755 and 1.1145, and the hump between them.
  const auto a = solve_negative(NegativeKind::kEi, 1.0, 0.0242, 2.89129717296592, 0.05);
  ASSERT_TRUE(a.has_value()) << a.error().reason;
  ASSERT_EQ(a->zero_ratios.size(), 2U);
  EXPECT_NEAR(a->zero_ratios[0], 0.8755, 1e-4);
  EXPECT_NEAR(a->zero_ratios[1], 1.1145, 1e-4);
  const unsigned seed = 20261222;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pd(1.0, 3.0), zd(0.0, 0.1), vd(0.02, 0.12);
  for (int c = 0; c < 300; ++c) {
    const double p = pd(rng), z = zd(rng), v = vd(rng);
    SCOPED_TRACE("seed 20261222 case " + std::to_string(c) + " P " + std::to_string(p) + " zeta " +
                 std::to_string(z) + " V " + std::to_string(v));
    const auto s = solve_negative(NegativeKind::kEi, 1.0, z, p, v);
    ASSERT_TRUE(s.has_value()) << s.error().reason;
    ASSERT_EQ(s->zero_ratios.size(), 2U);
    EXPECT_LT(s->zero_ratios[0], 1.0);
    EXPECT_GT(s->zero_ratios[1], 1.0);
    for (const double r : {0.5 * (s->zero_ratios[0] + 1.0), 0.5 * (1.0 + s->zero_ratios[1])})
      EXPECT_LE(residual_vibration(s->sequence, r, z), v * (1 + 1e-9)) << "between the zeros";
  }
}

TEST(NegativeShapers, PeaksBetweenTheTablesSolveFromTheInterpolatedFits) {
  // Between P = 1, 2, 3 the start is the three table fits interpolated in 1/P: Newton from it
  // converges at once, where the power-law guess it replaced left the negative EI to the
  // homotopy in P (median 17 Newton iterations over these requests, at most 56).
  const unsigned seed = 3;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pd(1.0, 3.0), zd(0.0, 0.1);
  for (int c = 0; c < 100; ++c) {
    const double p = pd(rng), z = zd(rng), v = c % 2 == 0 ? 0.05 : 0.10;  // Tables 3 and 4
    SCOPED_TRACE("seed 3 case " + std::to_string(c) + " P " + std::to_string(p) + " zeta " +
                 std::to_string(z) + " V " + std::to_string(v));
    for (const NegativeKind kind : {NegativeKind::kZv, NegativeKind::kZvd, NegativeKind::kEi}) {
      const auto s = solve_negative(kind, 1.0, z, p, v);
      ASSERT_TRUE(s.has_value()) << s.error().reason;
      EXPECT_LE(s->newton_iterations, 8) << "kind " << static_cast<int>(kind);
    }
  }
  // Above P = 3 the same fits extrapolated in 1/P: most designs converge at once (the
  // homotopy from P = 3 took a median of 11 Newton iterations); where the extrapolation
  // misses (the EI at P 4.95, zeta 0.19) the homotopy still answers.
  std::uniform_real_distribution<double> above(3.0, 5.0), za(0.0, 0.2);
  std::vector<int> iterations;
  for (int c = 0; c < 60; ++c) {
    const double p = above(rng), z = za(rng);
    SCOPED_TRACE("seed 3 above case " + std::to_string(c) + " P " + std::to_string(p) + " zeta " +
                 std::to_string(z));
    for (const NegativeKind kind : {NegativeKind::kZv, NegativeKind::kZvd, NegativeKind::kEi}) {
      const auto s = solve_negative(kind, 1.0, z, p, 0.05);
      ASSERT_TRUE(s.has_value()) << s.error().reason;
      iterations.push_back(s->newton_iterations);
    }
  }
  std::sort(iterations.begin(), iterations.end());
  EXPECT_LE(iterations[iterations.size() / 2], 6);
}

TEST(NegativeShapers, ClosedFormAndSolverAgreeUndamped) {
  auto solved = solve_negative(NegativeKind::kZv, 2.0, 0.0, 1.7);
  ASSERT_TRUE(solved);
  const ImpulseSequence closed = negative_zv_undamped(2.0, 1.7);
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_NEAR(solved->sequence[i].time_s, closed[i].time_s, 1e-12);
}

TEST(UnityMagnitudeZv, UndampedAndDamped) {
  auto u = design(Family::kUmZv, spec(1.0, 0.0, 1.0));
  ASSERT_TRUE(u);
  EXPECT_NEAR(u->sequence[1].time_s, 1.0 / 6.0, 1e-12);
  EXPECT_NEAR(u->sequence[2].time_s, 1.0 / 3.0, 1e-12);
  auto d = design(Family::kUmZv, spec(1.0, 0.15, 1.0));
  ASSERT_TRUE(d) << d.error().reason;
  EXPECT_LT(residual_vibration(d->sequence, 1.0, 0.15), 1e-9);
  for (const Impulse& i : d->sequence.impulses()) EXPECT_EQ(std::abs(i.amplitude), 1.0);
}
