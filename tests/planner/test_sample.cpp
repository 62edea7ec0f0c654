// planner::sample: per-axis setpoints of a timed path on the servo grid.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>

#include "quell/core/units.hpp"
#include "quell/geometry/shapes.hpp"
#include "quell/planner/timing.hpp"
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
using profiles::ProfileKind;
using quell_test::near;
using quell_test::uniform;

constexpr std::uint32_t kSeed = 20240918;
constexpr int kCases = 40;

// 1..5 segments: lines of length 0.05..1 m, arcs of radius 0.05..1 m with 0.05 <= |sweep| <= 2 pi.
constexpr quell_test::RandomPathOptions kPaths{.max_segments = 5, .min_sweep_rad = 0.05};

Point sample_point(const Trajectory& tr, std::size_t k) {
  return {tr.axes[0][k], tr.axes[1][k]};
}

TEST(Sample, GoldenLine) {
  // Hand computation: a 1 m line along x at 0.25 m/s lasts 4 s; at 2 Hz with a 1 s hold there
  // are ceil(5 / 0.5) + 1 = 11 samples, x = 0.125 k up to k = 8, then held at 1.
  TimingOptions o;
  o.law = ConstantSpeed{0.25};
  const TimedPath tp = time_path(PathBuilder({0, 0}).line_to({1, 0}).build(), o);
  const Trajectory tr = sample(tp, 2.0, 1.0);
  EXPECT_EQ(tr.t0_s, 0.0);
  EXPECT_EQ(tr.dt_s, 0.5);
  ASSERT_EQ(tr.axis_count(), 2u);
  ASSERT_EQ(tr.size(), 11u);
  for (std::size_t k = 0; k < 11; ++k) {
    EXPECT_DOUBLE_EQ(tr.axes[0][k], std::min(1.0, 0.125 * static_cast<double>(k))) << k;
    EXPECT_EQ(tr.axes[1][k], 0.0) << k;
  }
}

TEST(Sample, CountEndsAndSamplesOnThePathForRandomCases) {
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE(quell_test::trace("Sample", kSeed, c));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(c));
    const Path path = quell_test::random_path(rng, kPaths);
    TimingOptions o;
    double v_max = 0.0;
    if (c % 2 == 0) {
      v_max = uniform(rng, 0.05, 2.0);
      o.law = ConstantSpeed{v_max};
    } else {
      const Limits lim{uniform(rng, 0.05, 2.0), uniform(rng, 0.5, 10.0), uniform(rng, 5.0, 100.0)};
      v_max = lim.v_max_m_s;
      o.law = Profiled{c % 4 == 1 ? ProfileKind::kTrapezoidal : ProfileKind::kSCurve, lim};
    }
    const TimedPath tp = time_path(path, o);
    const double rate = uniform(rng, 20.0, 2000.0);
    const double hold = c % 3 == 0 ? 0.0 : uniform(rng, 0.0, 2.0);
    const Trajectory tr = sample(tp, rate, hold);
    const double dt = 1.0 / rate;
    const double end = tp.duration_s() + hold;

    EXPECT_EQ(tr.t0_s, 0.0);
    EXPECT_DOUBLE_EQ(tr.dt_s, dt);
    ASSERT_EQ(tr.axis_count(), 2u);
    ASSERT_EQ(tr.axes[1].size(), tr.size());
    // count = ceil((duration + hold) / dt) + 1: the last sample is the first at or after the
    // end (a time within 1e-9 dt of the end counts as the end, against rounding).
    const std::size_t n = tr.size();
    ASSERT_GE(n, 2u);
    if (std::abs(end / dt - std::round(end / dt)) > 1e-6) {
      EXPECT_EQ(n, static_cast<std::size_t>(std::ceil(end / dt)) + 1);
    }
    EXPECT_GE(tr.time_s(n - 1), end - 1e-9 * dt);
    EXPECT_LT(tr.time_s(n - 2), end);

    EXPECT_TRUE(near(sample_point(tr, 0), path.start(), 1e-12));
    EXPECT_TRUE(near(sample_point(tr, n - 1), path.end(), 1e-9));
    for (std::size_t k = 0; k < n; ++k) {
      const Point p = sample_point(tr, k);
      ASSERT_LT(path.closest(p).distance_m, 1e-9) << "sample " << k;
      ASSERT_EQ(p, tp.point_at(tr.time_s(k))) << "sample " << k;
      if (k > 0) {
        // A chord is never longer than the arc: spacing <= v_max dt.
        ASSERT_LE((p - sample_point(tr, k - 1)).norm(), v_max * dt * (1 + 1e-9) + 1e-12)
            << "sample " << k;
      }
      if (tr.time_s(k) >= tp.duration_s()) {
        ASSERT_TRUE(near(p, path.end(), 1e-12)) << "held sample " << k;
      }
    }
  }
}

TEST(Sample, ConstantSpeedSpacingOnALineIsSpeedTimesDt) {
  TimingOptions o;
  o.law = ConstantSpeed{0.3};
  const Path line = PathBuilder({0.2, 0.1}).line_to({1.4, -0.5}).build();
  const TimedPath tp = time_path(line, o);
  const Trajectory tr = sample(tp, 250.0);
  const double step = 0.3 / 250.0;
  for (std::size_t k = 1; k + 1 < tr.size(); ++k)
    ASSERT_NEAR((sample_point(tr, k) - sample_point(tr, k - 1)).norm(), step, 1e-12) << k;
  // The last step is the remainder, never longer.
  EXPECT_LE((sample_point(tr, tr.size() - 1) - sample_point(tr, tr.size() - 2)).norm(),
            step + 1e-12);
}

TEST(Sample, RejectsBadInputWithMessages) {
  TimingOptions o;
  o.law = ConstantSpeed{0.5};
  const TimedPath tp = time_path(geometry::square(1.0, 0.0), o);  // 8 s
  EXPECT_INVALID(sample(tp, 0.0), "planner::sample: servo_rate_hz = 0 Hz must be finite and > 0");
  EXPECT_INVALID(sample(tp, -100.0),
                 "planner::sample: servo_rate_hz = -100 Hz must be finite and > 0");
  EXPECT_INVALID(sample(tp, std::numeric_limits<double>::quiet_NaN()),
                 "planner::sample: servo_rate_hz = nan Hz must be finite and > 0");
  EXPECT_INVALID(sample(tp, 100.0, -1.0), "planner::sample: hold_s = -1 s must be finite and >= 0");
  EXPECT_INVALID(sample(tp, 100.0, std::numeric_limits<double>::infinity()),
                 "planner::sample: hold_s = inf s must be finite and >= 0");
  // 8 s at 2^27 Hz (dt = 2^-27 s exactly): 2^30 + 1 samples, over the 5e8 cap.
  EXPECT_INVALID(sample(tp, 134217728.0),
                 "planner::sample: the trajectory would have 1073741825 samples; at most "
                 "500000000 (lower servo_rate_hz or shorten the path)");
}

}  // namespace
}  // namespace quell::planner
