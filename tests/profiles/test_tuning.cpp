// Vibration-tuned moves (profiles/tuning.hpp): golden cases from the report's procedures, seeded
// random properties (limits, zero residual predicted and simulated, time bound) and a brute-force
// search showing that no other integer-metric move within the limits is shorter.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#include "quell/profiles/tuning.hpp"
#include "quell/profiles/vibration.hpp"
#include "simulated_residual.hpp"

namespace {

using quell::profiles::Limits;
using quell::profiles::MoveCase;
using quell::profiles::MoveProfile;
using quell::profiles::ProfileKind;
using quell::profiles::TunedMetric;
using quell::profiles::TunedMove;

constexpr double kZero = 1e-9;  // predicted residual of a tuned move

TunedMove tune_or_throw(ProfileKind kind, double d, Limits l, double f) {
  auto r = quell::profiles::tune(kind, d, l, f);
  if (!r) throw std::runtime_error(r.error().reason);
  return *r;
}

bool near_integer(double x, double tol = 1e-9) {
  return std::abs(x - std::round(x)) <= tol;
}

// Trapezoid x_f = 3, v = 2, a = 2, f = 1 (the report's FIG. 70 case): m1 = 1 already, so the
// tuning keeps the move (2.5 s).
TEST(TuneTrapezoid, KeepsAMoveThatIsAlreadyTuned) {
  const auto t = tune_or_throw(ProfileKind::kTrapezoidal, 3.0, {2.0, 2.0, {}}, 1.0);
  EXPECT_NEAR(t.tuned.duration_s(), 2.5, 1e-12);
  EXPECT_NEAR(t.untuned.duration_s(), 2.5, 1e-12);
  EXPECT_EQ(t.metric, TunedMetric::kM1);
  EXPECT_EQ(t.integer, 1);
  EXPECT_LT(quell::profiles::residual_vibration(t.tuned, 1.0, 0.0), kZero);
}

// Report procedure 8 (short move): x_f = 1.5, a_max = 1, v_max = 10, f = 2 Hz. v_actual =
// sqrt(1.5) = 1.2247 < 10 and sqrt(x_f / a_max) f = 2.449 > 1, so n_v = 2, v1 = a n_v / f = 1:
// t1 = 1 s, t2 = 1.5 s, 2.5 s (m1 = 2, and m2 = 3 too). The untuned triangle takes 2.449 s.
TEST(TuneTrapezoid, Procedure8ShortMove) {
  const auto t = tune_or_throw(ProfileKind::kTrapezoidal, 1.5, {10.0, 1.0, {}}, 2.0);
  EXPECT_EQ(t.untuned.move_case(), MoveCase::kVelocityReduced);
  EXPECT_NEAR(t.untuned.duration_s(), 2 * std::sqrt(1.5), 1e-12);
  EXPECT_NEAR(t.tuned.duration_s(), 2.5, 1e-12);
  EXPECT_NEAR(t.used.v_max_m_s, 1.0, 1e-12);
  EXPECT_NEAR(t.used.a_max_m_s2, 1.0, 1e-12);
  const auto m = t.tuned.metrics(2.0);
  EXPECT_NEAR(*m.m1, 2.0, 1e-12);
  EXPECT_NEAR(*m.m2, 3.0, 1e-12);
  EXPECT_LT(quell::profiles::residual_vibration(t.tuned, 2.0, 0.0), kZero);
  // Finding: 8d-f as printed, n_x = truncate(x_f / v_actual f) = 2, v1 = x_f f / n_x = 1.5 >
  // v_actual: the move stays the untuned triangle, m2 = 2.449 is no integer, and it rings.
  const auto printed = MoveProfile::trapezoidal(1.5, 1.5, 1.0);
  EXPECT_EQ(printed.move_case(), MoveCase::kVelocityReduced);
  EXPECT_GT(quell::profiles::residual_vibration(printed, 2.0, 0.0), 0.5);
}

// S-curve: x_f = 7, v = 2, a = 2, j = 4, f = 1 has m2 = 3.5, a "bad" move by Eq. 28... but m1 = 1
// is an integer, so it is already tuned. With j = 5 (m0 = 0.4), v = 2.6 (m1 = 1.3, m2 = 2.69)
// nothing is an integer: the tuning must change something and end at zero vibration.
TEST(TuneSCurve, TunesAnUntunedMove) {
  const auto kept = tune_or_throw(ProfileKind::kSCurve, 7.0, {2.0, 2.0, 4.0}, 1.0);
  EXPECT_NEAR(kept.tuned.duration_s(), kept.untuned.duration_s(), 1e-12);
  const auto t = tune_or_throw(ProfileKind::kSCurve, 7.0, {2.6, 2.0, 5.0}, 1.0);
  EXPECT_GT(quell::profiles::residual_vibration(t.untuned, 1.0, 0.0), 0.1);
  EXPECT_LT(quell::profiles::residual_vibration(t.tuned, 1.0, 0.0), kZero);
  EXPECT_LE(t.tuned.duration_s(), t.untuned.duration_s() + 1.0);
  std::cout << "s-curve tuned by " << quell::profiles::to_string(t.metric) << " = " << t.integer
            << ": " << t.untuned.duration_s() << " s -> " << t.tuned.duration_s() << " s\n";
}

// Parabolic: the tuned move meets the corrected rule (t5 f = h + 1/2, n1 or n2 integer), which
// the report's own rule would not guarantee.
TEST(TuneParabolic, MeetsTheCorrectedRule) {
  const auto t = tune_or_throw(ProfileKind::kParabolic, 5.0, {2.6, 2.0, 3.0}, 1.0);
  ASSERT_TRUE(t.half_period_count.has_value());
  const auto m = t.tuned.metrics(1.0);
  EXPECT_NEAR(*m.m1 + *m.m2, static_cast<double>(*t.half_period_count) + 0.5, 1e-9);
  EXPECT_TRUE(near_integer(*m.n1) || near_integer(*m.n2));
  EXPECT_LT(quell::profiles::residual_vibration(t.tuned, 1.0, 0.0), kZero);
  EXPECT_NEAR(t.tuned.duration_s(), static_cast<double>(*t.half_period_count) + 0.5, 1e-9);
}

TEST(Tune, RejectsBadInput) {
  EXPECT_THROW(quell::profiles::tune_trapezoidal(-1.0, 1.0, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(quell::profiles::tune_s_curve(1.0, 1.0, 1.0, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(quell::profiles::tune_parabolic(1.0, 1.0, 1.0, 1.0, std::nan("")),
               std::invalid_argument);
  EXPECT_THROW(quell::profiles::tune(ProfileKind::kSCurve, 1.0, {1.0, 1.0, {}}, 1.0),
               std::invalid_argument);
  try {
    (void)quell::profiles::tune_trapezoidal(1.0, 1.0, 1.0, -2.0);
    FAIL() << "negative frequency accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("frequency_hz = -2"), std::string::npos) << e.what();
  }
  // A move of more than 1e7 periods is not searched: no solution, with the reason.
  const auto far = quell::profiles::tune_trapezoidal(1e6, 1.0, 1.0, 100.0);
  ASSERT_FALSE(far.has_value());
  EXPECT_NE(far.error().reason.find("periods"), std::string::npos);
}

struct RandomCase {
  double d, v, a, j, f;
};

RandomCase random_case(std::mt19937& rng) {
  const auto log_uniform = [&rng](double lo, double hi) {
    std::uniform_real_distribution<double> u(std::log(lo), std::log(hi));
    return std::exp(u(rng));
  };
  return {log_uniform(1e-3, 10.0), log_uniform(0.05, 3.0), log_uniform(0.3, 30.0),
          log_uniform(1.0, 2000.0), log_uniform(0.2, 20.0)};
}

std::string describe(std::uint32_t seed, int i, ProfileKind kind, const RandomCase& c) {
  std::ostringstream os;
  os.precision(17);
  os << "seed " << seed << " case " << i << " " << quell::profiles::to_string(kind)
     << ": D = " << c.d << " m, v_max = " << c.v << " m/s, a_max = " << c.a
     << " m/s^2, jerk = " << c.j << " m/s^3, f = " << c.f << " Hz";
  return os.str();
}

// Seeded random moves: the tuned move reaches D, never exceeds a limit (exactly, no slack),
// leaves no predicted vibration at f, has an integer metric as reported, and is at most one
// period (trapezoid, S-curve) or two (parabolic) longer than the untuned move.
TEST(TuneProperties, RandomMovesMeetLimitsZeroVibrationAndTimeBound) {
  constexpr std::uint32_t kSeed = 424242;
  constexpr int kCases = 400;
  std::mt19937 rng(kSeed);
  double worst_residual = 0.0;
  double worst_extra[3] = {0.0, 0.0, 0.0};  // (T - T_u) / P per kind
  for (int i = 0; i < kCases; ++i) {
    const RandomCase c = random_case(rng);
    for (auto kind : {ProfileKind::kTrapezoidal, ProfileKind::kSCurve, ProfileKind::kParabolic}) {
      SCOPED_TRACE(describe(kSeed, i, kind, c));
      const Limits given{
          c.v, c.a, kind == ProfileKind::kTrapezoidal ? std::nullopt : std::optional<double>(c.j)};
      const auto r = quell::profiles::tune(kind, c.d, given, c.f);
      ASSERT_TRUE(r.has_value()) << r.error().reason;
      const MoveProfile& p = r->tuned;
      EXPECT_EQ(p.distance_m(), c.d);
      EXPECT_NEAR(p.at(p.duration_s()).position_m, c.d, 1e-12 * c.d);
      EXPECT_LE(p.peak_velocity_m_s(), c.v);
      EXPECT_LE(p.peak_acceleration_m_s2(), c.a);
      if (kind != ProfileKind::kTrapezoidal) {
        EXPECT_LE(*p.jerk_m_s3(), c.j);
      }
      EXPECT_LE(r->used.v_max_m_s, c.v);
      EXPECT_LE(r->used.a_max_m_s2, c.a);
      const double res = quell::profiles::residual_vibration(p, c.f, 0.0);
      EXPECT_LT(res, kZero);
      worst_residual = std::max(worst_residual, res);
      const auto m = p.metrics(c.f);
      const std::optional<double> claimed = r->metric == TunedMetric::kM0   ? m.m0
                                            : r->metric == TunedMetric::kM1 ? m.m1
                                            : r->metric == TunedMetric::kM2 ? m.m2
                                            : r->metric == TunedMetric::kN1 ? m.n1
                                                                            : m.n2;
      ASSERT_TRUE(claimed.has_value());
      EXPECT_NEAR(*claimed, static_cast<double>(r->integer), 1e-6);
      const double periods = kind == ProfileKind::kParabolic ? 2.0 : 1.0;
      const double extra = (p.duration_s() - r->untuned.duration_s()) * c.f;
      EXPECT_LE(extra, periods + 1e-9);
      auto& w = worst_extra[static_cast<int>(kind)];
      w = std::max(w, extra);
    }
  }
  std::cout << "largest tuned residual " << worst_residual << "; largest extra time (periods): "
            << "trapezoid " << worst_extra[0] << ", s-curve " << worst_extra[1] << ", parabolic "
            << worst_extra[2] << '\n';
}

// Tuned moves on a simulated mode: no ringing left (<= 1e-6 of a step), while the untuned ones
// ring.
TEST(TuneProperties, SimulatedResidualOfTunedMovesIsZero) {
  constexpr std::uint32_t kSeed = 99;
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 6; ++i) {
    const RandomCase c{0.2 + 2 * u(rng), 0.3 + 1.5 * u(rng), 1 + 4 * u(rng), 5 + 30 * u(rng),
                       0.5 + 1.5 * u(rng)};
    for (auto kind : {ProfileKind::kTrapezoidal, ProfileKind::kSCurve, ProfileKind::kParabolic}) {
      SCOPED_TRACE(describe(kSeed, i, kind, c));
      const auto t = tune_or_throw(kind, c.d, {c.v, c.a, c.j}, c.f);
      EXPECT_LT(quell_test::simulated_residual(t.tuned, c.f, 0.0, 2e-5), 1e-6);
    }
  }
}

// Brute force: moves within the limits built with an integer metric (trapezoid m1, m2; S-curve
// m0, m1, m2) from a grid over the free limits, or parabolic moves with t5 f = h + 1/2 and n1 or
// n2 integer from a grid over their free time; none with zero residual is shorter than the tuned
// move.
TEST(TuneOptimality, NoIntegerMetricMoveWithinTheLimitsIsShorter) {
  constexpr std::uint32_t kSeed = 31337;
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  constexpr int kGrid = 40;
  int checked = 0;
  for (int i = 0; i < 12; ++i) {
    const RandomCase c{0.1 + 3 * u(rng), 0.3 + 2 * u(rng), 0.5 + 4 * u(rng), 2 + 20 * u(rng),
                       0.4 + 1.6 * u(rng)};
    const double big_p = 1.0 / c.f;
    for (auto kind : {ProfileKind::kTrapezoidal, ProfileKind::kSCurve, ProfileKind::kParabolic}) {
      SCOPED_TRACE(describe(kSeed, i, kind, c));
      const Limits given{c.v, c.a, c.j};
      const double best = tune_or_throw(kind, c.d, given, c.f).tuned.duration_s();
      const auto check = [&](double v, double a, double j) {
        if (!(v > 0 && a > 0 && j > 0) || v > c.v || a > c.a || j > c.j) return;
        const auto p = MoveProfile::make(kind, c.d, {v, a, j});
        if (quell::profiles::residual_vibration(p, c.f, 0.0) > 1e-9) return;
        ++checked;
        EXPECT_GE(p.duration_s(), best * (1 - 1e-12))
            << "v = " << v << " a = " << a << " j = " << j;
      };
      const int n_max = static_cast<int>(std::ceil(best * c.f)) + 1;
      for (int n = 1; n <= n_max; ++n) {
        for (int g = 1; g <= kGrid; ++g) {
          for (int h = 1; h <= kGrid; ++h) {
            const double a = c.a * g / kGrid, j = c.j * h / kGrid, v = c.v * h / kGrid;
            if (kind == ProfileKind::kTrapezoidal) {
              if (h > 1) continue;
              check(n * a / c.f, a, c.j);    // m1 = n
              check(c.d * c.f / n, a, c.j);  // m2 = n
            } else if (kind == ProfileKind::kSCurve) {
              check(v, a, a * c.f / n);    // m0 = n
              check(n * a / c.f, a, j);    // m1 = n
              check(c.d * c.f / n, a, j);  // m2 = n
            }
          }
        }
      }
      if (kind == ProfileKind::kParabolic) {
        // Every t5 = (h + 1/2) P shorter than the tuned move: n2 (p2 = n P, grid over p1) and n1
        // (p1 = (h - n1) P / 2, grid over p2); none may be feasible.
        for (int h = 0; (h + 0.5) * big_p < best * (1 - 1e-9); ++h) {
          const double t5 = (h + 0.5) * big_p;
          const auto build = [&](double p1, double p2) {
            const double q = t5 - p1;
            if (p2 <= 0 || p1 < p2 / 2 || q < p1 + p2) return;
            const double v = c.d / (q - p2 * p2 / (12 * p1));
            const double a = v / p1;
            check(v, a, a / p2);
          };
          for (int n = 1; 2 * n * big_p <= t5; ++n)
            for (int g = 0; g <= 4 * kGrid; ++g)
              build(n * big_p / 2 + g * (t5 / 2) / (4 * kGrid), n * big_p);
          for (int n1 = 0; n1 < h; ++n1)
            for (int g = 1; g <= 4 * kGrid; ++g) {
              const double p1 = (h - n1) * big_p / 2;
              build(p1, 2 * p1 * g / (4 * kGrid));
            }
        }
      }
    }
  }
  std::cout << "brute force: " << checked << " zero-vibration moves within the limits checked\n";
  EXPECT_GT(checked, 100);
}

}  // namespace
