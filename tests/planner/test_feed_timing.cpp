// time_toolpath: golden trapezoids, junction speeds and arc speeds, and seeded property tests
// that the sampled per-axis velocity and acceleration never exceed the machine's limits; with
// jerk limits: the reachable speed against brute-force integration, single lines against the
// profiles module's S-curve, and seeded per-axis jerk bounds and continuity at move boundaries.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include "quell/core/units.hpp"
#include "quell/planner/timing.hpp"
#include "quell_test/message.hpp"
#include "quell_test/seeded.hpp"

namespace quell::planner {
namespace {

using geometry::Point;
using quell_test::message_of;
using quell_test::uniform;

FeedTiming limits(double vx, double ax, double vy, double ay, CornerMode mode) {
  FeedTiming f;
  f.axes = {{vx, ax, std::nullopt}, {vy, ay, std::nullopt}};
  f.rapid_speed_m_s = 1.0;
  f.corners = mode;
  return f;
}

geometry::Segment line(const Point& a, const Point& b) {
  return geometry::Segment(geometry::Line{a, b});
}

// Golden: a 0.1 m line along x at feed 0.05 m/s, a_x = 0.5 m/s^2: accelerate for 0.1 s over
// 2.5 mm, cruise 95 mm, decelerate: duration L / v + v / a = 2 + 0.1 s.
TEST(FeedTiming, StraightLineIsATrapezoid) {
  Toolpath t(Point::Zero());
  t.feed(line({0, 0}, {0.1, 0}), 0.05);
  const TimedPath tp = time_toolpath(t, limits(1.0, 0.5, 1.0, 0.5, CornerMode::kStop));
  EXPECT_NEAR(tp.duration_s(), 2.1, 1e-12);
  EXPECT_NEAR(tp.speed_at(1.0), 0.05, 1e-15);
  EXPECT_NEAR(tp.arc_length_at(0.1), 0.0025, 1e-15);
}

// A diagonal line: each axis sees cos 45 of the path speed and acceleration, so the path may
// run sqrt 2 faster than the axis limit.
TEST(FeedTiming, DiagonalLineUsesPerAxisLimits) {
  Toolpath t(Point::Zero());
  t.feed(line({0, 0}, {1, 1}), 10.0);
  const TimedPath tp = time_toolpath(t, limits(0.1, 1.0, 0.1, 1.0, CornerMode::kStop));
  EXPECT_NEAR(tp.speed_at(0.5 * tp.duration_s()), 0.1 * std::sqrt(2.0), 1e-12);
}

// Golden junction speed (the junction-deviation model): a 90 degree corner, a = 2 m/s^2,
// delta = 0.01 mm: v^2 = a delta c / (1 - c), c = cos 45.
TEST(FeedTiming, JunctionDeviationSpeedAtARightAngle) {
  Toolpath t(Point::Zero());
  t.feed(line({0, 0}, {0.5, 0}), 1.0);
  t.feed(line({0.5, 0}, {0.5, 0.5}), 1.0);
  FeedTiming f = limits(1.0, 2.0, 1.0, 3.0, CornerMode::kJunctionDeviation);
  f.junction_deviation_m = 1e-5;
  const TimedPath tp = time_toolpath(t, f);
  const double c = std::cos(kPi / 4);
  const double expected = std::sqrt(2.0 * 1e-5 * c / (1 - c));
  // The corner is at s = 0.5; find its time by bisection on the monotone arc length.
  double lo = 0, hi = tp.duration_s();
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (tp.arc_length_at(mid) < 0.5 ? lo : hi) = mid;
  }
  EXPECT_NEAR(tp.speed_at(hi), expected, 1e-9);
  // Stopping there instead takes longer.
  EXPECT_LT(tp.duration_s(),
            time_toolpath(t, limits(1.0, 2.0, 1.0, 3.0, CornerMode::kStop)).duration_s());
}

// A full circle of radius R at a high feed runs at sqrt(a R / sqrt 2).
TEST(FeedTiming, ArcSpeedLimitedByCurvature) {
  Toolpath t(Point(0.02, 0));
  t.feed(geometry::Segment(geometry::Arc{Point::Zero(), 0.02, 0.0, kTwoPi}), 10.0);
  const TimedPath tp = time_toolpath(t, limits(5.0, 1.0, 5.0, 2.0, CornerMode::kStop));
  EXPECT_NEAR(tp.speed_at(0.5 * tp.duration_s()), std::sqrt(1.0 * 0.02 / std::sqrt(2.0)), 1e-12);
}

TEST(FeedTiming, DwellsStopAndWait) {
  Toolpath t(Point::Zero());
  t.feed(line({0, 0}, {0.1, 0}), 0.05);
  t.dwell(0.5);
  t.feed(line({0.1, 0}, {0.2, 0}), 0.05);
  const TimedPath tp = time_toolpath(t, limits(1.0, 0.5, 1.0, 0.5, CornerMode::kJunctionDeviation));
  EXPECT_NEAR(tp.duration_s(), 2 * 2.1 + 0.5, 1e-12);
  EXPECT_EQ(tp.speed_at(2.3), 0.0);
  EXPECT_NEAR(tp.point_at(2.3).x(), 0.1, 1e-15);
}

TEST(FeedTiming, RejectsBadLimits) {
  Toolpath t(Point::Zero());
  t.feed(line({0, 0}, {0.1, 0}), 0.05);
  FeedTiming f = limits(1.0, -1.0, 1.0, 1.0, CornerMode::kStop);
  EXPECT_EQ(message_of([&] { (void)time_toolpath(t, f); }),
            "planner::time_toolpath: axes[0] (x).a_max_m_s2 = -1 m/s^2 must be finite and > 0");
  f.axes.pop_back();
  EXPECT_EQ(message_of([&] { (void)time_toolpath(t, f); }),
            "planner::time_toolpath: axes.size() = 1 must be 2 (x and y)");
  EXPECT_EQ(message_of([&] {
              (void)time_toolpath(Toolpath(Point::Zero()), limits(1, 1, 1, 1, CornerMode::kStop));
            }),
            "planner::time_toolpath: the toolpath has no move");
}

// A random feed toolpath: lines at random headings and tangent or kinked arcs.
Toolpath random_toolpath(std::mt19937& rng, bool lines_only) {
  Toolpath t(Point::Zero());
  const int n = std::uniform_int_distribution<int>(1, 10)(rng);
  double heading = uniform(rng, -kPi, kPi);
  for (int k = 0; k < n; ++k) {
    const Point p = t.current();
    const double feed = uniform(rng, 0.01, 0.5);
    if (lines_only || uniform(rng, 0, 1) < 0.5) {
      const double len = uniform(rng, 0.002, 0.1);
      t.feed(line(p, p + len * Point(std::cos(heading), std::sin(heading))), feed);
    } else {
      const double r = uniform(rng, 0.002, 0.05);
      const double sweep = uniform(rng, 0.1, kTwoPi) * (uniform(rng, 0, 1) < 0.5 ? 1 : -1);
      const double side = sweep > 0 ? 1.0 : -1.0;
      const Point c = p + side * r * Point(-std::sin(heading), std::cos(heading));
      const Point d = p - c;
      const geometry::Segment arc(geometry::Arc{c, r, std::atan2(d.y(), d.x()), sweep});
      t.feed(arc, feed);
      heading += sweep;
    }
    if (uniform(rng, 0, 1) < 0.6) heading += uniform(rng, -2.5, 2.5);  // a corner
  }
  return t;
}

// Per-axis velocity and acceleration from the sampled trajectory (finite differences, which
// for continuous velocity never exceed the true peaks) stay within the limits plus 1e-6
// relative. Junction corners change the velocity's direction at once, so there only the
// velocity is checked.
TEST(FeedTiming, SeededSampledTrajectoriesStayWithinTheLimits) {
  constexpr std::uint32_t kSeed = 7100;
  constexpr double kTol = 1e-6;
  double used_v = 0.0, used_a = 0.0;  // largest fraction of a limit reached: the test bites
  for (int c = 0; c < 60; ++c) {
    SCOPED_TRACE(quell_test::trace("feed limits", kSeed, c));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(c));
    const CornerMode mode = c % 3 == 0   ? CornerMode::kStop
                            : c % 3 == 1 ? CornerMode::kBlend
                                         : CornerMode::kJunctionDeviation;
    const Toolpath t = random_toolpath(rng, mode == CornerMode::kBlend);
    FeedTiming f = limits(uniform(rng, 0.05, 0.5), uniform(rng, 0.5, 5), uniform(rng, 0.05, 0.5),
                          uniform(rng, 0.5, 5), mode);
    f.blend_tolerance_m = uniform(rng, 1e-5, 1e-3);
    const TimedPath tp = time_toolpath(t, f);
    const Trajectory traj = sample(tp, 2000.0, 0.01);
    const std::vector<AxisPeak> peak = peak_rates(traj);
    for (std::size_t a = 0; a < 2; ++a) {
      EXPECT_LE(peak[a].v_m_s, f.axes[a].v_max_m_s * (1 + kTol)) << "axis " << a;
      used_v = std::max(used_v, peak[a].v_m_s / f.axes[a].v_max_m_s);
      if (mode != CornerMode::kJunctionDeviation) {
        EXPECT_LE(peak[a].a_m_s2, f.axes[a].a_max_m_s2 * (1 + kTol)) << "axis " << a;
        used_a = std::max(used_a, peak[a].a_m_s2 / f.axes[a].a_max_m_s2);
      }
    }
    // Ends where the toolpath ends, at rest.
    const std::size_t last = traj.size() - 1;
    EXPECT_NEAR(traj.axes[0][last], t.current().x(), 1e-12);
    EXPECT_NEAR(traj.axes[1][last], t.current().y(), 1e-12);
    if (mode == CornerMode::kBlend) {
      // The blended path stays within the tolerance of the programmed one.
      const geometry::Path programmed = t.path();
      const geometry::Path& blended = tp.path();
      for (int k = 0; k <= 400; ++k) {
        const Point p = blended.point_at(blended.length_m() * k / 400.0);
        EXPECT_LE(programmed.closest(p).distance_m, f.blend_tolerance_m * (1 + 1e-9) + 1e-15);
      }
    }
  }
  EXPECT_GT(used_v, 0.99);
  EXPECT_GT(used_a, 0.99);
}

// peak_rates on a parabola x = t^2 / 2 (a = 1): second differences are exact.
TEST(FeedTiming, PeakRatesGolden) {
  Trajectory tr{0.0, 0.01, {std::vector<double>(101)}};
  for (std::size_t k = 0; k <= 100; ++k) tr.axes[0][k] = 0.5 * std::pow(0.01 * k, 2);
  const auto p = peak_rates(tr);
  EXPECT_NEAR(p[0].a_m_s2, 1.0, 1e-9);
  EXPECT_NEAR(p[0].v_m_s, 0.995, 1e-9);  // (1^2 - 0.99^2) / 2 / 0.01
}

}  // namespace
}  // namespace quell::planner

namespace quell::planner {
namespace {

// Lead arcs: quarter circles of the given radius, tangent to the loop at its start and end,
// on the asked side (the centre of the in-arc is r to the left / right of the start).
TEST(LeadArcs, TangentQuarterArcsOnTheAskedSide) {
  const geometry::Path loop = geometry::PathBuilder({0, 0})
                                  .line_to({0.1, 0})
                                  .line_to({0.1, 0.05})
                                  .line_to({0, 0.05})
                                  .line_to({0, 0})
                                  .build();
  for (const bool left : {true, false}) {
    SCOPED_TRACE(left ? "left" : "right");
    Toolpath t(Point(-0.1, -0.1));
    t.cut(loop, 0.02, LeadArcs{0.004, left});
    const auto& m = t.moves();
    ASSERT_EQ(m.size(), 1u + 1u + 4u + 1u);  // rapid, in-arc, 4 sides, out-arc
    const geometry::Arc& in = m[1].segment.as_arc();
    EXPECT_NEAR(in.radius_m, 0.004, 1e-15);
    EXPECT_NEAR(std::abs(in.sweep_rad), kPi / 2, 1e-15);
    EXPECT_NEAR(in.center.y(), left ? 0.004 : -0.004, 1e-15);
    const geometry::Path all = t.path();
    EXPECT_NEAR(all.turn_angle_rad(2), 0.0, 1e-12);  // in-arc -> first side
    EXPECT_NEAR(all.turn_angle_rad(6), 0.0, 1e-12);  // last side -> out-arc
    EXPECT_LT((m[1].segment.end() - loop.start()).norm(), 1e-15);
  }
}

}  // namespace
}  // namespace quell::planner

// ---------------------------------------------------------------- jerk limits

namespace quell::planner {
namespace {

using geometry::Point;
using quell_test::message_of;
using quell_test::uniform;

FeedTiming jerk_limits(double vx, double ax, double jx, double vy, double ay, double jy,
                       CornerMode mode) {
  FeedTiming f;
  f.axes = {{vx, ax, jx}, {vy, ay, jy}};
  f.rapid_speed_m_s = 1.0;
  f.corners = mode;
  return f;
}

// Brute force, independent of the closed forms: integrate the time-optimal rule towards v1
// (jerk +j while the acceleration is below a and ramping it down now would not yet reach v1,
// then constant a, then -j until the acceleration is back to 0) in steps of h with exact
// constant-jerk updates, and return the length covered. Switching only at step boundaries
// makes the error O(h / duration) relative.
double brute_force_change_length(double v0, double v1, double a, double j, int steps) {
  const double dv = v1 - v0;
  const double duration = dv / a + 2.0 * std::sqrt(dv / j);  // >= the true one in both cases
  const double h = duration / steps;
  double s = 0.0, v = v0, acc = 0.0;
  bool down = false;
  for (int k = 0; k < 4 * steps; ++k) {
    if (!down && v + acc * acc / (2.0 * j) >= v1) down = true;
    const double jk = down ? -j : (acc >= a ? 0.0 : j);
    double step = h;
    if (down && acc - j * h < 0.0) step = acc / j;  // end exactly at zero acceleration
    if (!down && jk > 0.0 && acc + j * h > a) step = (a - acc) / j;  // reach a exactly
    s += step * (v + step * (0.5 * acc + step * jk / 6.0));
    v += step * (acc + 0.5 * step * jk);
    acc += step * jk;
    if (down && !(acc > 0.0)) break;
  }
  return s;
}

TEST(JerkTiming, ReachableSpeedMatchesBruteForceIntegration) {
  constexpr std::uint32_t kSeed = 7300;
  for (int c = 0; c < 60; ++c) {
    SCOPED_TRACE(quell_test::trace("reachable speed", kSeed, c));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(c));
    const double v0 = c % 4 == 0 ? 0.0 : uniform(rng, 0.0, 0.5);
    const double a = uniform(rng, 0.5, 5.0), j = uniform(rng, 5.0, 500.0);
    // Lengths on both sides of the one where a is just reached, (2 v0 + a^2 / j) a / j.
    const double len = (2 * v0 + a * a / j) * a / j * std::exp(uniform(rng, -4.0, 3.0));
    const double v1 = reachable_speed_m_s(v0, len, a, j);
    ASSERT_GT(v1, v0);
    // The closed forms invert each other, up to the rounding of dv = v1 - v0 (eps v1 / dv
    // relative; the length grows at least like sqrt(dv)).
    const double tol = (1e-12 + 2e-16 * v1 / (v1 - v0)) * len;
    EXPECT_NEAR(speed_change_length_m(v0, v1, a, j), len, tol);
    EXPECT_NEAR(speed_change_length_m(v1, v0, a, j), len, tol);
    // Brute force at 2e5 steps: within 1e-4 of len; 1 % more speed needs clearly more length.
    EXPECT_NEAR(brute_force_change_length(v0, v1, a, j, 200000), len, 1e-4 * len);
    const double v_more = v0 + 1.01 * (v1 - v0);
    EXPECT_GT(brute_force_change_length(v0, v_more, a, j, 200000), len * (1 + 1e-3));
  }
}

TEST(JerkTiming, ReachableSpeedGoldenAndWithoutJerk) {
  // Without jerk: v^2 = v0^2 + 2 a L.
  EXPECT_DOUBLE_EQ(reachable_speed_m_s(0.3, 0.2, 2.0, std::nullopt), std::sqrt(0.09 + 0.8));
  // From rest, a not reached: mean speed v / 2 for 2 sqrt(v / j), L = v sqrt(v / j); with
  // v = 0.01, j = 100: L = 0.01 * 0.01 = 1e-4 m (a_peak = sqrt(v j) = 1 < a = 2).
  EXPECT_NEAR(reachable_speed_m_s(0.0, 1e-4, 2.0, 100.0), 0.01, 1e-15);
  // From rest, a reached: v = 1, a = 2, j = 100: duration v / a + a / j = 0.52 s, L = 0.26 m.
  EXPECT_NEAR(reachable_speed_m_s(0.0, 0.26, 2.0, 100.0), 1.0, 1e-14);
  EXPECT_NEAR(speed_change_length_m(0.0, 1.0, 2.0, 100.0), 0.26, 1e-15);
  // A very large jerk tends to the trapezoid.
  EXPECT_NEAR(reachable_speed_m_s(0.3, 0.2, 2.0, 1e12), std::sqrt(0.89), 1e-6);
  EXPECT_EQ(message_of([] { (void)reachable_speed_m_s(0.0, 0.1, 1.0, -5.0); }),
            "planner::reachable_speed_m_s: jerk_m_s3 = -5 m/s^3 must be finite and > 0");
  EXPECT_EQ(message_of([] { (void)speed_change_length_m(-1.0, 0.1, 1.0, 5.0); }),
            "planner::speed_change_length_m: v0_m_s = -1 m/s must be finite and >= 0");
}

// A single line rest to rest: the S-curve move of the profiles module (an independent
// implementation, report Eqs. 13-16) under the path limits of the line's direction, in
// duration and position at every sampled time. Long lines (full case) and short ones.
TEST(JerkTiming, LineRestToRestEqualsProfilesSCurve) {
  constexpr std::uint32_t kSeed = 7400;
  for (int c = 0; c < 40; ++c) {
    SCOPED_TRACE(quell_test::trace("line vs s_curve", kSeed, c));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(c));
    const double heading = uniform(rng, -kPi, kPi);
    const Point u(std::cos(heading), std::sin(heading));
    const bool long_line = c < 20;
    const double len = long_line ? uniform(rng, 0.5, 2.0) : uniform(rng, 1e-5, 0.05);
    const double feed = uniform(rng, 0.05, 0.5);
    const FeedTiming f = jerk_limits(
        uniform(rng, 0.05, 0.5), uniform(rng, 0.5, 5), uniform(rng, 20, 500),
        uniform(rng, 0.05, 0.5), uniform(rng, 0.5, 5), uniform(rng, 20, 500), CornerMode::kStop);
    Toolpath t(Point(0.1, -0.2));
    t.feed(line(t.current(), t.current() + len * u), feed);
    double v = feed, a = 1e300, j = 1e300;
    for (int i = 0; i < 2; ++i) {
      const double ui = std::abs(u[i]);
      v = std::min(v, f.axes[i].v_max_m_s / ui);
      a = std::min(a, f.axes[i].a_max_m_s2 / ui);
      j = std::min(j, *f.axes[i].j_max_m_s3 / ui);
    }
    const profiles::MoveProfile p = profiles::MoveProfile::s_curve(len, v, a, j);
    if (long_line) {
      ASSERT_NEAR(p.peak_velocity_m_s(), v, 1e-15 * v);  // it cruises
    }
    const TimedPath tp = time_toolpath(t, f);
    EXPECT_NEAR(tp.duration_s(), p.duration_s(), 1e-9);
    for (int k = 0; k <= 200; ++k) {
      const double tk = p.duration_s() * k / 200.0;
      ASSERT_NEAR(tp.arc_length_at(tk), p.at(tk).position_m, 1e-9) << "t = " << tk;
      ASSERT_NEAR(tp.speed_at(tk), p.at(tk).velocity_m_s, 1e-9) << "t = " << tk;
    }
  }
}

// A full circle at a high feed and a low jerk runs at (j R^2 / sqrt 5)^(1/3).
TEST(JerkTiming, ArcSpeedLimitedByCurvatureJerk) {
  Toolpath t(Point(0.02, 0));
  t.feed(geometry::Segment(geometry::Arc{Point::Zero(), 0.02, 0.0, kTwoPi}), 10.0);
  const TimedPath tp =
      time_toolpath(t, jerk_limits(5.0, 100.0, 3.0, 5.0, 100.0, 2.0, CornerMode::kStop));
  EXPECT_NEAR(tp.speed_at(0.5 * tp.duration_s()), std::cbrt(2.0 * 0.02 * 0.02 / std::sqrt(5.0)),
              1e-12);
}

TEST(JerkTiming, RejectsBadJerkLimits) {
  Toolpath t(Point::Zero());
  t.feed(line({0, 0}, {0.1, 0}), 0.05);
  FeedTiming f = jerk_limits(1, 1, std::nan(""), 1, 1, 10, CornerMode::kStop);
  EXPECT_EQ(message_of([&] { (void)time_toolpath(t, f); }),
            "planner::time_toolpath: axes[0] (x).j_max_m_s3 = nan m/s^3 must be finite and > 0");
  f.axes[0].j_max_m_s3 = 0.0;
  EXPECT_EQ(message_of([&] { (void)time_toolpath(t, f); }),
            "planner::time_toolpath: axes[0] (x).j_max_m_s3 = 0 m/s^3 must be finite and > 0");
  f.axes[0].j_max_m_s3 = 10.0;
  f.axes[1].j_max_m_s3.reset();
  EXPECT_EQ(message_of([&] { (void)time_toolpath(t, f); }),
            "planner::time_toolpath: axes[1] (y).j_max_m_s3 is missing: give a jerk limit for "
            "both axes or for none");
}

// Speed, acceleration and arc length at the end of a move (relative to the path).
struct MoveEnd {
  double s, v, a;
};
MoveEnd move_end(const TimedMove& m) {
  const double T = m.duration_s;
  if (m.jerk) {
    const JerkPiece& p = *m.jerk;
    return {m.s_start_m + T * p.v0_m_s + T * T * p.a0_m_s2 / 2 + T * T * T * p.jerk_m_s3 / 6,
            p.v0_m_s + T * p.a0_m_s2 + T * T * p.jerk_m_s3 / 2, p.a0_m_s2 + T * p.jerk_m_s3};
  }
  return {m.s_start_m + m.length_m, m.ramp->v0_m_s + T * m.ramp->a_m_s2, 0.0};  // dwells
}

// Seeded random toolpaths (lines and tangent or kinked arcs) under jerk limits, sampled at
// 10 kHz. In stop mode the velocity, acceleration and jerk per axis are continuous-enough
// (velocity and acceleration continuous) for the finite differences to stay below the true
// peaks, which the timing keeps within the limits; the allowance on the jerk is 1e-6 relative
// plus 0.01 m/s^3: the third difference of positions of up to 1 m carries a rounding error of
// about 8 * 1.1e-16 m / dt^3 = 9e-4 m/s^3 at dt = 1e-4 s (limits are >= 20 m/s^3). Junction
// and blend modes: velocity (and acceleration in blend mode) only. The limits are reached:
// the jerk of some axis above 95 % of its limit in most stop cases. Continuity of s, v, a at
// every move boundary, from the moves' own constant-jerk pieces.
TEST(JerkTiming, SeededStopModeStaysWithinVelocityAccelerationAndJerk) {
  constexpr std::uint32_t kSeed = 7500;
  constexpr double kTol = 1e-6, kJerkAbs = 0.01;
  double used_v = 0.0, used_a = 0.0, used_j = 0.0;
  int stop_cases = 0, jerk_reached = 0;
  for (int c = 0; c < 60; ++c) {
    SCOPED_TRACE(quell_test::trace("jerk limits", kSeed, c));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(c));
    const CornerMode mode = c % 4 == 1   ? CornerMode::kBlend
                            : c % 4 == 3 ? CornerMode::kJunctionDeviation
                                         : CornerMode::kStop;
    const Toolpath t = random_toolpath(rng, mode == CornerMode::kBlend);
    FeedTiming f =
        jerk_limits(uniform(rng, 0.05, 0.5), uniform(rng, 0.5, 5), uniform(rng, 20, 500),
                    uniform(rng, 0.05, 0.5), uniform(rng, 0.5, 5), uniform(rng, 20, 500), mode);
    f.blend_tolerance_m = uniform(rng, 1e-5, 1e-3);
    const TimedPath tp = time_toolpath(t, f);
    const auto& mv = tp.moves();
    for (std::size_t k = 0; k + 1 < mv.size(); ++k) {
      const MoveEnd e = move_end(mv[k]);
      const TimedMove& n = mv[k + 1];
      const MoveEnd s{n.s_start_m, n.jerk ? n.jerk->v0_m_s : n.ramp->v0_m_s,
                      n.jerk ? n.jerk->a0_m_s2 : 0.0};
      ASSERT_NEAR(mv[k].t_start_s + mv[k].duration_s, n.t_start_s, 1e-12) << "move " << k;
      ASSERT_NEAR(e.s, s.s, 1e-12) << "move " << k;
      ASSERT_NEAR(e.v, s.v, 1e-12) << "move " << k;
      ASSERT_NEAR(e.a, s.a, 1e-9) << "move " << k;
      // The same through the public evaluation, just before and at the boundary.
      ASSERT_NEAR(tp.arc_length_at(n.t_start_s - 1e-12), tp.arc_length_at(n.t_start_s), 1e-11);
      ASSERT_NEAR(tp.speed_at(n.t_start_s - 1e-12), tp.speed_at(n.t_start_s), 1e-9);
    }
    const Trajectory traj = sample(tp, 10000.0, 0.01);
    const std::vector<AxisPeak> peak = peak_rates(traj);
    double case_j = 0.0;
    for (std::size_t a = 0; a < 2; ++a) {
      const AxisLimits& l = f.axes[a];
      EXPECT_LE(peak[a].v_m_s, l.v_max_m_s * (1 + kTol)) << "axis " << a;
      used_v = std::max(used_v, peak[a].v_m_s / l.v_max_m_s);
      if (mode != CornerMode::kJunctionDeviation) {
        EXPECT_LE(peak[a].a_m_s2, l.a_max_m_s2 * (1 + kTol)) << "axis " << a;
        used_a = std::max(used_a, peak[a].a_m_s2 / l.a_max_m_s2);
      }
      if (mode == CornerMode::kStop) {
        EXPECT_LE(peak[a].j_m_s3, *l.j_max_m_s3 * (1 + kTol) + kJerkAbs) << "axis " << a;
        case_j = std::max(case_j, peak[a].j_m_s3 / *l.j_max_m_s3);
      }
    }
    if (mode == CornerMode::kStop) {
      ++stop_cases;
      jerk_reached += case_j > 0.95 ? 1 : 0;
      used_j = std::max(used_j, case_j);
    }
    const std::size_t last = traj.size() - 1;
    EXPECT_NEAR(traj.axes[0][last], t.current().x(), 1e-12);
    EXPECT_NEAR(traj.axes[1][last], t.current().y(), 1e-12);
  }
  EXPECT_GT(used_v, 0.99);
  EXPECT_GT(used_a, 0.99);
  EXPECT_GT(used_j, 0.99);
  EXPECT_GE(jerk_reached, stop_cases * 8 / 10) << jerk_reached << " of " << stop_cases;
}

// peak_rates on a cubic x = t^3 / 6 (jerk 1): third differences are exact.
TEST(JerkTiming, PeakRatesThirdDifferenceGolden) {
  Trajectory tr{0.0, 0.01, {std::vector<double>(101)}};
  for (std::size_t k = 0; k <= 100; ++k) tr.axes[0][k] = std::pow(0.01 * k, 3) / 6;
  EXPECT_NEAR(peak_rates(tr)[0].j_m_s3, 1.0, 1e-7);
}

}  // namespace
}  // namespace quell::planner
