// Property tests over seeded random moves: continuity, monotonicity, limits, end state, derivative
// consistency and the duration formulas of the report.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "quell/profiles/profile.hpp"

namespace {

using quell::profiles::Limits;
using quell::profiles::MoveCase;
using quell::profiles::MoveProfile;
using quell::profiles::ProfileKind;

constexpr std::uint32_t kSeed = 20240611;
constexpr int kCases = 600;
constexpr double kRel = 1e-12;  // relative tolerance for limits and the end state

struct Case {
  double d, v, a, j;
};

std::string describe(ProfileKind kind, int index, const Case& c) {
  std::ostringstream os;
  os.precision(17);
  os << "seed " << kSeed << " case " << index << " kind " << quell::profiles::to_string(kind)
     << ": D = " << c.d << " m, v_max = " << c.v << " m/s, a_max = " << c.a
     << " m/s^2, jerk = " << c.j << " m/s^3";
  return os.str();
}

// Log-uniform limits spanning long moves, short moves and jerk-limited accelerations.
Case random_case(std::mt19937& rng) {
  const auto log_uniform = [&rng](double lo, double hi) {
    std::uniform_real_distribution<double> u(std::log(lo), std::log(hi));
    return std::exp(u(rng));
  };
  return {log_uniform(1e-4, 20.0), log_uniform(0.02, 3.0), log_uniform(0.3, 50.0),
          log_uniform(1.0, 5000.0)};
}

void check_move(const MoveProfile& p, const Case& c) {
  const double d = c.d;
  const double v_pk = p.peak_velocity_m_s();
  const double a_pk = p.peak_acceleration_m_s2();
  const double big_t = p.duration_s();
  const bool jerk_limited = p.kind() != ProfileKind::kTrapezoidal;

  // Peaks within the requested limits; the case says which were reached.
  EXPECT_LE(v_pk, c.v * (1 + kRel));
  EXPECT_LE(a_pk, c.a * (1 + kRel));
  const MoveCase mc = p.move_case();
  const bool v_full = mc == MoveCase::kFull || mc == MoveCase::kAccelerationReduced;
  const bool a_full = mc == MoveCase::kFull || mc == MoveCase::kVelocityReduced;
  if (v_full) {
    EXPECT_EQ(v_pk, c.v);
  } else {
    EXPECT_LT(v_pk, c.v);
  }
  if (a_full) {
    EXPECT_EQ(a_pk, c.a);
  } else {
    EXPECT_LT(a_pk, c.a);
  }

  // Duration formulas of the report, from the actual peaks.
  double expected_t = 0.0;
  switch (p.kind()) {
    case ProfileKind::kTrapezoidal:  // Eq. 3: t1 + t2
      expected_t = v_pk / a_pk + d / v_pk;
      break;
    case ProfileKind::kSCurve:  // Eq. 16: t0 + t1 + t2
      expected_t = a_pk / c.j + v_pk / a_pk + d / v_pk;
      break;
    case ProfileKind::kParabolic:  // t5 = p3 + p4 + p1 (corrected Eq. 36)
      expected_t = d / v_pk + a_pk * a_pk * a_pk / (12 * v_pk * c.j * c.j) + v_pk / a_pk;
      break;
  }
  EXPECT_NEAR(big_t, expected_t, kRel * expected_t);

  // Segments: contiguous from 0 to the duration, within the limits.
  const auto segs = p.segments();
  ASSERT_FALSE(segs.empty());
  EXPECT_EQ(segs.front().t_start_s, 0.0);
  double t_end = 0.0;
  double max_v = 0.0, max_a = 0.0;
  for (const auto& s : segs) {
    EXPECT_GT(s.duration_s, 0.0);
    EXPECT_NEAR(s.t_start_s, t_end, kRel * big_t);
    t_end = s.t_start_s + s.duration_s;
    EXPECT_LE(std::abs(s.a0_m_s2), c.a * (1 + kRel));
    if (jerk_limited) {
      EXPECT_LE(std::abs(s.jerk_m_s3), c.j * (1 + kRel));
    } else {
      EXPECT_EQ(s.jerk_m_s3, 0.0);
    }
    const double a_end = s.a0_m_s2 + s.jerk_m_s3 * s.duration_s;
    EXPECT_LE(std::abs(a_end), c.a * (1 + kRel));
    max_v = std::max(max_v, s.v0_m_s);
    max_a = std::max({max_a, std::abs(s.a0_m_s2), std::abs(a_end)});
  }
  EXPECT_NEAR(t_end, big_t, kRel * big_t);
  EXPECT_NEAR(max_a, a_pk, kRel * a_pk);  // the peak acceleration is actually reached

  // Exact end state of the last segment's polynomial: D, at rest (acceleration 0 for the
  // jerk-limited S-curve; the trapezoid and parabolic end on a step of -a to 0).
  const auto& last = segs.back();
  const double tau = last.duration_s;
  const double p_end =
      last.p0_m + tau * (last.v0_m_s + tau * (last.a0_m_s2 / 2 + tau * last.jerk_m_s3 / 6));
  const double v_end = last.v0_m_s + tau * (last.a0_m_s2 + tau * last.jerk_m_s3 / 2);
  const double a_end = last.a0_m_s2 + tau * last.jerk_m_s3;
  EXPECT_NEAR(p_end, d, kRel * d);
  EXPECT_NEAR(v_end, 0.0, kRel * v_pk);
  if (p.kind() == ProfileKind::kSCurve) {
    EXPECT_NEAR(a_end, 0.0, kRel * a_pk);
  }
  const auto at_end = p.at(big_t);
  EXPECT_EQ(at_end.position_m, d);
  EXPECT_EQ(at_end.velocity_m_s, 0.0);
  EXPECT_EQ(at_end.acceleration_m_s2, 0.0);
  EXPECT_NEAR(p.at(std::nextafter(big_t, 0.0)).position_m, d, kRel * d);
  const auto before = p.at(-1e-9 * big_t);
  EXPECT_EQ(before.position_m, 0.0);
  EXPECT_EQ(before.velocity_m_s, 0.0);

  // Continuity of position and velocity across each boundary (jumps in acceleration allowed).
  for (const auto& s : segs) {
    const double tb = s.t_start_s;
    const double eps = 1e-9 * big_t;
    const auto l = p.at(tb - eps), r = p.at(tb + eps);
    EXPECT_NEAR(l.position_m, r.position_m, 2 * eps * v_pk * (1 + 1e-6) + kRel * d);
    EXPECT_NEAR(l.velocity_m_s, r.velocity_m_s, 2 * eps * a_pk * (1 + 1e-6) + kRel * v_pk);
    max_v = std::max(max_v, r.velocity_m_s);
  }
  EXPECT_NEAR(max_v, v_pk, 1e-9 * v_pk);  // the peak velocity is actually reached

  // Sampled: monotone position, |v|, |a|, |jerk| within the limits, v = dp/dt, a = dv/dt.
  constexpr int kSamples = 1500;
  const double h = 1e-6 * big_t;  // central-difference step, s
  double prev_pos = 0.0;
  for (int k = 0; k <= kSamples; ++k) {
    const double t = (-0.05 + 1.1 * k / kSamples) * big_t;
    const auto s = p.at(t);
    EXPECT_GE(s.position_m, prev_pos - kRel * d);
    prev_pos = s.position_m;
    EXPECT_GE(s.velocity_m_s, -kRel * v_pk);
    EXPECT_LE(s.velocity_m_s, c.v * (1 + kRel));
    EXPECT_LE(std::abs(s.acceleration_m_s2), c.a * (1 + kRel));
    if (jerk_limited) {
      EXPECT_LE(std::abs(s.jerk_m_s3), c.j * (1 + kRel));
    }
    const auto sp = p.at(t + h), sm = p.at(t - h);
    const double dp_dt = (sp.position_m - sm.position_m) / (2 * h);
    // Truncation <= jerk h^2 / 6 (or a_pk h near a step in acceleration); rounding ~ eps D / h.
    const double tol = a_pk * h + 1e-9 * (d / big_t + v_pk);
    EXPECT_NEAR(dp_dt, s.velocity_m_s, tol);
    const double dv_dt = (sp.velocity_m_s - sm.velocity_m_s) / (2 * h);
    const bool near_step = std::any_of(segs.begin(), segs.end(), [&](const auto& sg) {
      return std::abs(t - sg.t_start_s) <= h || std::abs(t - big_t) <= h;
    });
    if (!near_step) {
      const double jerk_bound = jerk_limited ? c.j : 0.0;
      EXPECT_NEAR(dv_dt, s.acceleration_m_s2, jerk_bound * h + 1e-9 * (v_pk / big_t + a_pk));
    }
  }
}

class RandomMoves : public testing::TestWithParam<ProfileKind> {};

TEST_P(RandomMoves, ContinuousMonotoneWithinLimitsAndExactAtTheEnd) {
  const ProfileKind kind = GetParam();
  std::mt19937 rng(kSeed);
  std::array<int, 4> case_count{};
  for (int i = 0; i < kCases; ++i) {
    const Case c = random_case(rng);
    SCOPED_TRACE(describe(kind, i, c));
    const auto p = MoveProfile::make(kind, c.d, Limits{c.v, c.a, c.j});
    ++case_count[static_cast<int>(p.move_case())];
    check_move(p, c);
    if (HasFailure()) break;  // one reported case is enough to debug
  }
  // The random limits must exercise every short-move case the kind has.
  EXPECT_GE(case_count[static_cast<int>(MoveCase::kFull)], 30);
  EXPECT_GE(case_count[static_cast<int>(MoveCase::kVelocityReduced)], 30);
  if (kind != ProfileKind::kTrapezoidal) {
    EXPECT_GE(case_count[static_cast<int>(MoveCase::kAccelerationReduced)], 30);
    EXPECT_GE(case_count[static_cast<int>(MoveCase::kBothReduced)], 30);
  } else {
    EXPECT_EQ(case_count[static_cast<int>(MoveCase::kAccelerationReduced)], 0);
    EXPECT_EQ(case_count[static_cast<int>(MoveCase::kBothReduced)], 0);
  }
}

INSTANTIATE_TEST_SUITE_P(AllKinds, RandomMoves,
                         testing::Values(ProfileKind::kTrapezoidal, ProfileKind::kSCurve,
                                         ProfileKind::kParabolic),
                         [](const auto& info) {
                           return std::string(quell::profiles::to_string(info.param));
                         });

// The short-move equations hold for the actual peaks (the velocity is reduced only as far as
// the report's equations say): trapezoid D = v^2/a; S-curve D = v (a/j + v/a), and D = 2 a^3/j^2
// when a is also reduced; parabolic D = v^2/a + v a/j - a^3/(12 j^2), and D = (2/3) a^3/j^2.
TEST(RandomMoves, ShortMovesSolveTheReportsEquations) {
  std::mt19937 rng(kSeed + 1);
  for (int i = 0; i < kCases; ++i) {
    const Case c = random_case(rng);
    for (auto kind : {ProfileKind::kTrapezoidal, ProfileKind::kSCurve, ProfileKind::kParabolic}) {
      SCOPED_TRACE(describe(kind, i, c));
      const auto p = MoveProfile::make(kind, c.d, Limits{c.v, c.a, c.j});
      const double v = p.peak_velocity_m_s(), a = p.peak_acceleration_m_s2(), j = c.j;
      const MoveCase mc = p.move_case();
      if (mc != MoveCase::kVelocityReduced && mc != MoveCase::kBothReduced) continue;
      double covered = 0.0;
      if (kind == ProfileKind::kTrapezoidal) covered = v * v / a;
      if (kind == ProfileKind::kSCurve) {
        covered = mc == MoveCase::kBothReduced ? 2 * a * a * a / (j * j) : v * (a / j + v / a);
      }
      if (kind == ProfileKind::kParabolic) {
        covered = mc == MoveCase::kBothReduced ? 2.0 / 3.0 * a * a * a / (j * j)
                                               : v * v / a + v * a / j - a * a * a / (12 * j * j);
      }
      EXPECT_NEAR(covered, c.d, 1e-12 * c.d);
    }
  }
}

}  // namespace
