// planner::time_path and TimedPath: constant speed and profiled moves between corners.
// Seeded property cases build their own std::mt19937 from kSeed + case, so a failure
// (SCOPED_TRACE prints both) reruns alone.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "quell/core/units.hpp"
#include "quell/geometry/shapes.hpp"
#include "quell/planner/timing.hpp"
#include "quell/profiles/profile.hpp"
#include "quell_test/geometry.hpp"
#include "quell_test/message.hpp"
#include "quell_test/random_path.hpp"
#include "quell_test/seeded.hpp"

namespace quell::planner {
namespace {

using geometry::Path;
using geometry::PathBuilder;
using geometry::Point;
using profiles::Limits;
using profiles::MoveProfile;
using profiles::ProfileKind;
using quell_test::near;
using quell_test::uniform;

constexpr std::uint32_t kSeed = 20240917;
constexpr int kCases = 40;

// 1..6 segments: lines of length 0.05..1 m, arcs of radius 0.05..1 m with any sweep
// 0.05 <= |sweep| <= 2 pi.
constexpr quell_test::RandomPathOptions kPaths{.max_segments = 6, .min_sweep_rad = 0.05};

ProfileKind random_kind(std::mt19937& rng) {
  const int k = std::uniform_int_distribution<int>(0, 2)(rng);
  return k == 0 ? ProfileKind::kTrapezoidal
                : (k == 1 ? ProfileKind::kSCurve : ProfileKind::kParabolic);
}

Limits random_limits(std::mt19937& rng) {
  return Limits{uniform(rng, 0.05, 2.0), uniform(rng, 0.2, 10.0), uniform(rng, 2.0, 200.0)};
}

TimingOptions constant(double speed) {
  TimingOptions o;
  o.law = ConstantSpeed{speed};
  return o;
}

TimingOptions profiled(ProfileKind kind, const Limits& limits) {
  TimingOptions o;
  o.law = Profiled{kind, limits};
  return o;
}

const Limits kLimits{0.5, 2.0, 20.0};  // v_max m/s, a_max m/s^2, jerk m/s^3

// ---------------------------------------------------------------- constant speed

TEST(ConstantSpeed, GoldenLine) {
  // Hand computation: a 2 m line at 0.25 m/s takes 8 s; at t = 3 s it is 0.75 m along.
  const Path line = PathBuilder({1.0, -1.0}).line_to({1.0, 1.0}).build();
  const TimedPath tp = time_path(line, constant(0.25));
  EXPECT_DOUBLE_EQ(tp.duration_s(), 8.0);
  EXPECT_DOUBLE_EQ(tp.arc_length_at(3.0), 0.75);
  EXPECT_DOUBLE_EQ(tp.speed_at(3.0), 0.25);
  EXPECT_TRUE(near(tp.point_at(3.0), Point(1.0, -0.25), 1e-15));
  ASSERT_EQ(tp.moves().size(), 1u);
  EXPECT_FALSE(tp.moves()[0].profile.has_value());
}

TEST(ConstantSpeed, DurationArcLengthAndEndsOnRandomPaths) {
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE(quell_test::trace("ConstantSpeed", kSeed, c));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(c));
    const Path path = quell_test::random_path(rng, kPaths);
    const double v = uniform(rng, 0.01, 3.0);
    const TimedPath tp = time_path(path, constant(v));
    const double len = path.length_m();
    const double dur = len / v;

    // One move over the whole path, corners ignored, no profile.
    ASSERT_EQ(tp.moves().size(), 1u);
    const TimedMove& m = tp.moves()[0];
    EXPECT_EQ(m.s_start_m, 0.0);
    EXPECT_EQ(m.t_start_s, 0.0);
    EXPECT_DOUBLE_EQ(m.length_m, len);
    EXPECT_DOUBLE_EQ(m.duration_s, dur);
    EXPECT_FALSE(m.profile.has_value());
    EXPECT_DOUBLE_EQ(tp.duration_s(), dur);
    EXPECT_DOUBLE_EQ(tp.path().length_m(), len);

    // s(t) = v t inside, clamped outside; speed v inside, 0 outside.
    for (int k = 0; k <= 50; ++k) {
      const double t = dur * uniform(rng, 0.0, 1.0);
      ASSERT_NEAR(tp.arc_length_at(t), v * t, 1e-12 * (1 + len)) << "t = " << t;
      ASSERT_NEAR(tp.speed_at(t), v, 1e-14 * v) << "t = " << t;  // L / (L / v)
      ASSERT_TRUE(near(tp.point_at(t), path.point_at(std::min(len, v * t)), 1e-9)) << "t = " << t;
    }
    EXPECT_EQ(tp.arc_length_at(0.0), 0.0);
    EXPECT_EQ(tp.arc_length_at(-1.0), 0.0);
    EXPECT_EQ(tp.arc_length_at(dur), len);
    EXPECT_EQ(tp.arc_length_at(dur + 7.0), len);
    EXPECT_EQ(tp.speed_at(-1e-9), 0.0);
    EXPECT_EQ(tp.speed_at(dur), 0.0);
    EXPECT_EQ(tp.speed_at(dur + 1.0), 0.0);
    EXPECT_TRUE(near(tp.point_at(0.0), path.start(), 1e-12));
    EXPECT_TRUE(near(tp.point_at(-3.0), path.start(), 1e-12));
    EXPECT_TRUE(near(tp.point_at(dur + 1e-6), path.end(), 1e-12));
    EXPECT_TRUE(near(tp.point_at(dur + 100.0), path.end(), 1e-12));
  }
}

TEST(ConstantSpeed, IgnoresCornersOfASquare) {
  // The report's idealisation: corners taken at full speed, so the square is one move.
  const Path sq = geometry::square(1.0, 0.3);
  const TimedPath tp = time_path(sq, constant(0.4));
  ASSERT_EQ(tp.moves().size(), 1u);
  EXPECT_DOUBLE_EQ(tp.duration_s(), 10.0);  // 4 m / 0.4 m/s
  EXPECT_DOUBLE_EQ(tp.speed_at(2.5), 0.4);  // at the first corner (s = 1 m)
}

// ---------------------------------------------------------------- profiled moves

class ProfiledSquare : public ::testing::TestWithParam<ProfileKind> {};

TEST_P(ProfiledSquare, SplitsAtTheThreeCornersAndStopsAtEach) {
  const ProfileKind kind = GetParam();
  constexpr double kSide = 1.0;
  const Path sq = geometry::square(kSide, 0.3);
  const TimedPath tp = time_path(sq, profiled(kind, kLimits));
  const MoveProfile single = MoveProfile::make(kind, kSide, kLimits);

  // Corners at s = 1, 2, 3 plus start and end: 4 moves, one per side.
  ASSERT_EQ(tp.moves().size(), 4u);
  double t = 0.0;
  for (std::size_t k = 0; k < 4; ++k) {
    SCOPED_TRACE("move " + std::to_string(k));
    const TimedMove& m = tp.moves()[k];
    EXPECT_NEAR(m.s_start_m, kSide * static_cast<double>(k), 1e-12);
    EXPECT_NEAR(m.length_m, kSide, 1e-12);
    EXPECT_NEAR(m.t_start_s, t, 1e-12);
    ASSERT_TRUE(m.profile.has_value());
    EXPECT_EQ(m.profile->kind(), kind);
    // Per-move duration equals the profile's for that distance and those limits.
    EXPECT_DOUBLE_EQ(m.duration_s, single.duration_s());
    EXPECT_DOUBLE_EQ(m.duration_s, m.profile->duration_s());
    // The move reaches its segment length.
    EXPECT_NEAR(m.profile->at(m.duration_s).position_m, m.length_m, 1e-12);
    EXPECT_NEAR(tp.arc_length_at(m.t_start_s + m.duration_s), m.s_start_m + m.length_m, 1e-12);
    // At rest at both ends of the move, at the corner point.
    EXPECT_NEAR(tp.speed_at(m.t_start_s), 0.0, 1e-12);
    EXPECT_NEAR(tp.speed_at(m.t_start_s + m.duration_s - 1e-9), 0.0, 1e-6);
    EXPECT_TRUE(near(tp.point_at(m.t_start_s), sq.segments()[k].start(), 1e-12));
    // Mid-move the profile is followed exactly.
    const double mid = 0.37 * m.duration_s;
    EXPECT_NEAR(tp.arc_length_at(m.t_start_s + mid), m.s_start_m + m.profile->at(mid).position_m,
                1e-12);
    EXPECT_NEAR(tp.speed_at(m.t_start_s + mid), m.profile->at(mid).velocity_m_s, 1e-12);
    t += single.duration_s();
  }
  EXPECT_NEAR(tp.duration_s(), 4.0 * single.duration_s(), 1e-12);
  EXPECT_EQ(tp.speed_at(tp.duration_s()), 0.0);
  EXPECT_TRUE(near(tp.point_at(tp.duration_s()), sq.end(), 1e-12));
}

TEST_P(ProfiledSquare, SpeedNeverExceedsVMaxAndArcLengthNeverDecreases) {
  const ProfileKind kind = GetParam();
  const Path sq = geometry::square(1.0, -0.7);
  const TimedPath tp = time_path(sq, profiled(kind, kLimits));
  const double h = 1e-3;
  double prev = tp.arc_length_at(0.0);
  for (double t = h; t <= tp.duration_s() + h; t += h) {
    const double v = tp.speed_at(t);
    ASSERT_LE(v, kLimits.v_max_m_s * (1 + 1e-12)) << "t = " << t;
    ASSERT_GE(v, -1e-12) << "t = " << t;
    // Independent of speed_at: the arc length itself grows no faster than v_max.
    const double s = tp.arc_length_at(t);
    ASSERT_GE(s, prev - 1e-12) << "t = " << t;
    ASSERT_LE(s - prev, kLimits.v_max_m_s * h * (1 + 1e-9)) << "t = " << t;
    prev = s;
  }
  // A 1 m side under v_max = 0.5 m/s, a_max = 2 m/s^2 reaches v_max.
  double peak = 0.0;
  for (double t = 0.0; t <= tp.duration_s(); t += h) peak = std::max(peak, tp.speed_at(t));
  EXPECT_NEAR(peak, kLimits.v_max_m_s, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(AllKinds, ProfiledSquare,
                         ::testing::Values(ProfileKind::kTrapezoidal, ProfileKind::kSCurve,
                                           ProfileKind::kParabolic),
                         [](const ::testing::TestParamInfo<ProfileKind>& info) {
                           return std::string(profiles::to_string(info.param));
                         });

TEST(Profiled, CircleWithoutCornersIsOneMove) {
  const Path c = geometry::circle(0.5, 0.2);
  const TimedPath tp = time_path(c, profiled(ProfileKind::kSCurve, kLimits));
  ASSERT_EQ(tp.moves().size(), 1u);
  EXPECT_NEAR(tp.moves()[0].length_m, kTwoPi * 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(tp.duration_s(),
                   MoveProfile::make(ProfileKind::kSCurve, kTwoPi * 0.5, kLimits).duration_s());
}

TEST(Profiled, TangentJointIsNotACornerButAKinkIs) {
  // A line then a tangent quarter arc: no corner at 1e-6 rad, one move, no stop at the joint.
  const Path tangent = PathBuilder({0, 0}).line_to({1, 0}).arc({1, 1}, kPi / 2).build();
  const TimedPath tp = time_path(tangent, profiled(ProfileKind::kTrapezoidal, kLimits));
  ASSERT_EQ(tp.moves().size(), 1u);
  const MoveProfile& p = *tp.moves()[0].profile;
  // Find the time the joint (s = 1 m) is passed: speed there is v_max (1 m > v^2/a = 0.125 m).
  double t_joint = 0.0;
  while (p.at(t_joint).position_m < 1.0) t_joint += 1e-4;
  EXPECT_NEAR(tp.speed_at(t_joint), kLimits.v_max_m_s, 1e-12);

  // A kink of atan(0.1) = 0.0997 rad: a corner below that tolerance, not above it.
  const Path kinked = PathBuilder({0, 0}).line_to({1, 0}).line_to({2, 0.1}).build();
  TimingOptions o = profiled(ProfileKind::kTrapezoidal, kLimits);
  o.corner_tolerance_rad = 0.05;
  EXPECT_EQ(time_path(kinked, o).moves().size(), 2u);
  o.corner_tolerance_rad = 0.2;
  EXPECT_EQ(time_path(kinked, o).moves().size(), 1u);
  o.corner_tolerance_rad = 0.0;  // 0 is allowed: every non-tangent joint is a corner
  EXPECT_EQ(time_path(kinked, o).moves().size(), 2u);
}

TEST(Profiled, RandomPathsMovesAreContiguousAndRespectTheLimits) {
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE(quell_test::trace("Profiled", kSeed, c));
    std::mt19937 rng(kSeed + 1000 + static_cast<std::uint32_t>(c));
    const Path path = quell_test::random_path(rng, kPaths);
    const ProfileKind kind = random_kind(rng);
    const Limits lim = random_limits(rng);
    TimingOptions o = profiled(kind, lim);
    o.corner_tolerance_rad = 1e-6;
    const TimedPath tp = time_path(path, o);
    const std::vector<std::size_t> corners = path.corner_indices(1e-6);
    ASSERT_EQ(tp.moves().size(), corners.size() + 1);

    double s = 0.0, t = 0.0;
    for (std::size_t k = 0; k < tp.moves().size(); ++k) {
      const TimedMove& m = tp.moves()[k];
      const double s_end =
          k < corners.size() ? path.segment_start_s_m(corners[k]) : path.length_m();
      EXPECT_NEAR(m.s_start_m, s, 1e-12);
      EXPECT_NEAR(m.length_m, s_end - s, 1e-12);
      EXPECT_NEAR(m.t_start_s, t, 1e-9);
      ASSERT_TRUE(m.profile.has_value());
      EXPECT_DOUBLE_EQ(m.duration_s, MoveProfile::make(kind, m.length_m, lim).duration_s());
      EXPECT_NEAR(tp.speed_at(m.t_start_s), 0.0, 1e-12);  // stopped at every corner
      s += m.length_m;
      t += m.duration_s;
    }
    EXPECT_NEAR(s, path.length_m(), 1e-12);
    EXPECT_NEAR(tp.duration_s(), t, 1e-9);
    EXPECT_EQ(tp.arc_length_at(tp.duration_s()), path.length_m());

    const double h = tp.duration_s() / 2000.0;
    double prev = 0.0;
    for (int k = 1; k <= 2000; ++k) {
      const double tk = h * k;
      ASSERT_LE(tp.speed_at(tk), lim.v_max_m_s * (1 + 1e-12)) << "t = " << tk;
      const double sk = tp.arc_length_at(tk);
      ASSERT_GE(sk, prev - 1e-12) << "t = " << tk;
      ASSERT_LE(sk - prev, lim.v_max_m_s * h * (1 + 1e-9)) << "t = " << tk;
      prev = sk;
    }
  }
}

// ---------------------------------------------------------------- rejected input

TEST(TimePath, RejectsBadInputWithMessages) {
  const Path sq = geometry::square(1.0, 0.0);
  EXPECT_INVALID(time_path(sq, constant(0.0)),
                 "planner::time_path: speed_m_s = 0 m/s must be finite and > 0");
  EXPECT_INVALID(time_path(sq, constant(-2.0)),
                 "planner::time_path: speed_m_s = -2 m/s must be finite and > 0");
  EXPECT_INVALID(time_path(sq, constant(std::numeric_limits<double>::quiet_NaN())),
                 "planner::time_path: speed_m_s = nan m/s must be finite and > 0");
  EXPECT_INVALID(time_path(sq, constant(std::numeric_limits<double>::infinity())),
                 "planner::time_path: speed_m_s = inf m/s must be finite and > 0");

  TimingOptions tol = constant(1.0);
  tol.corner_tolerance_rad = kPi;
  EXPECT_INVALID(time_path(sq, tol),
                 "planner::time_path: corner_tolerance_rad = 3.141592653589793 rad must be finite "
                 "and in [0, 3.141592653589793)");
  tol.corner_tolerance_rad = -0.1;
  EXPECT_INVALID(time_path(sq, tol),
                 "planner::time_path: corner_tolerance_rad = -0.1 rad must be finite and in [0, "
                 "3.141592653589793)");

  // The profile's own validation names the profile factory and the limits field.
  EXPECT_INVALID(time_path(sq, profiled(ProfileKind::kSCurve, Limits{0.5, 2.0, std::nullopt})),
                 "profiles::MoveProfile::make: limits.jerk_m_s3 is missing; a scurve profile "
                 "requires it");
  EXPECT_INVALID(time_path(sq, profiled(ProfileKind::kParabolic, Limits{0.5, 2.0, std::nullopt})),
                 "profiles::MoveProfile::make: limits.jerk_m_s3 is missing; a parabolic profile "
                 "requires it");
  EXPECT_INVALID(time_path(sq, profiled(ProfileKind::kTrapezoidal, Limits{0.0, 2.0, std::nullopt})),
                 "profiles::MoveProfile::make: limits.v_max_m_s = 0 m/s must be finite and > 0");
  // A trapezoid needs no jerk.
  EXPECT_NO_THROW((void)time_path(sq, profiled(ProfileKind::kTrapezoidal, Limits{0.5, 2.0, {}})));
}

TEST(TimedPathCtor, RejectsNoMoves) {
  EXPECT_INVALID(TimedPath(geometry::square(1.0, 0.0), {}),
                 "planner::TimedPath: moves is empty; a timed path needs at least 1");
}

}  // namespace
}  // namespace quell::planner
