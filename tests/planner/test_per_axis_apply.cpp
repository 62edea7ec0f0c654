// shaping::apply / shaping::align for per-axis shapers (DelayAlignment), on planner output.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "quell/core/units.hpp"
#include "quell/geometry/shapes.hpp"
#include "quell/planner/timing.hpp"
#include "quell/shaping/apply.hpp"
#include "quell/shaping/closed_form.hpp"
#include "quell_test/message.hpp"
#include "quell_test/seeded.hpp"

namespace quell::shaping {
namespace {

using geometry::Point;
using quell_test::uniform;

constexpr std::uint32_t kSeed = 20240919;
constexpr int kCases = 40;

// 1..5 impulses, times in [0, 2] s, amplitudes in [0.05, 1] except the third, negative and at
// most 0.02 in size: the gain stays >= 0.05 + 0.05 - 0.02 > 0.
ImpulseSequence random_sequence(std::mt19937& rng) {
  const int n = std::uniform_int_distribution<int>(1, 5)(rng);
  std::vector<Impulse> imps;
  for (int i = 0; i < n; ++i)
    imps.push_back({uniform(rng, 0.0, 2.0), uniform(rng, 0.05, 1.0) * (i == 2 ? -0.02 : 1.0)});
  return ImpulseSequence(imps);
}

TEST(Align, ZvdCentroidGolden) {
  // Independent computation: ZVD amplitudes 1, 2K, K^2 over (1+K)^2 at 0, T_d/2, T_d, so the
  // centroid is T_d (K + K^2) / (1 + K)^2 = T_d K / (1 + K); K = exp(-zeta pi / sqrt(1-zeta^2)).
  const double f = 1.5, zeta = 0.05;
  const double td = 1.0 / (f * std::sqrt(1 - zeta * zeta));
  const double k = std::exp(-zeta * kPi / std::sqrt(1 - zeta * zeta));
  EXPECT_NEAR(zvd(f, zeta).centroid_s(), td * k / (1 + k), 1e-14);
}

TEST(Align, CentroidAlignmentEqualisesCentroidsByShiftingOnly) {
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE(quell_test::trace("Align", kSeed, c));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(c));
    const int axes = std::uniform_int_distribution<int>(1, 4)(rng);
    std::vector<ImpulseSequence> in;
    for (int a = 0; a < axes; ++a) in.push_back(random_sequence(rng));
    double target = 0.0;
    for (const auto& s : in) target = std::max(target, s.centroid_s());

    const std::vector<ImpulseSequence> out = align(in, DelayAlignment::kCentroid);
    ASSERT_EQ(out.size(), in.size());
    for (std::size_t a = 0; a < in.size(); ++a) {
      SCOPED_TRACE("axis " + std::to_string(a));
      EXPECT_NEAR(out[a].centroid_s(), target, 1e-12);
      ASSERT_EQ(out[a].size(), in[a].size());
      const double shift = target - in[a].centroid_s();
      EXPECT_GE(shift, 0.0);  // causal: only delays
      for (std::size_t i = 0; i < in[a].size(); ++i) {
        EXPECT_EQ(out[a][i].amplitude, in[a][i].amplitude) << "impulse " << i;
        EXPECT_NEAR(out[a][i].time_s - in[a][i].time_s, shift, 1e-12) << "impulse " << i;
      }
      EXPECT_NEAR(out[a].gain(), in[a].gain(), 1e-15);
    }
    // kNone hands the sequences back unchanged.
    const std::vector<ImpulseSequence> none = align(in, DelayAlignment::kNone);
    ASSERT_EQ(none.size(), in.size());
    for (std::size_t a = 0; a < in.size(); ++a)
      for (std::size_t i = 0; i < in[a].size(); ++i) {
        EXPECT_EQ(none[a][i].time_s, in[a][i].time_s);
        EXPECT_EQ(none[a][i].amplitude, in[a][i].amplitude);
      }
  }
  EXPECT_TRUE(align({}, DelayAlignment::kCentroid).empty());
}

TEST(Align, TheLatestAxisIsNotMoved) {
  // x: ZVD at 1 Hz (centroid ~0.50 s), y: ZVD at 1.5 Hz (~0.33 s): only y is delayed.
  const std::vector<ImpulseSequence> in{zvd(1.0, 0.05), zvd(1.5, 0.05)};
  const auto out = align(in, DelayAlignment::kCentroid);
  for (std::size_t i = 0; i < in[0].size(); ++i) EXPECT_EQ(out[0][i].time_s, in[0][i].time_s);
  EXPECT_NEAR(out[1][0].time_s, in[0].centroid_s() - in[1].centroid_s(), 1e-15);
}

TEST(Align, TargetIsTheLargestCentroidEvenWhenItIsNegative) {
  // A leading sequence (gain 0.5, centroid (1 * 0 - 0.5 * 1) / 0.5 = -1 s) is the latest one
  // here, so it stays where it is; the other (centroid -1.5 s) is delayed by 0.5 s.
  const ImpulseSequence lead({{0.0, 1.0}, {1.0, -0.5}});
  const ImpulseSequence more({{0.0, 1.0}, {1.5, -0.5}});
  ASSERT_DOUBLE_EQ(lead.centroid_s(), -1.0);
  ASSERT_DOUBLE_EQ(more.centroid_s(), -1.5);
  const auto out = align({lead, more}, DelayAlignment::kCentroid);
  EXPECT_EQ(out[0][0].time_s, 0.0);
  EXPECT_EQ(out[0][1].time_s, 1.0);
  EXPECT_NEAR(out[1][0].time_s, 0.5, 1e-15);
  EXPECT_NEAR(out[1].centroid_s(), -1.0, 1e-15);
}

TEST(ApplyPerAxis, MatchesSingleAxisApplyOfTheAlignedSequencesAndEndsAtTheFinalValues) {
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE(quell_test::trace("ApplyPerAxis", kSeed, c));
    std::mt19937 rng(kSeed + 500 + static_cast<std::uint32_t>(c));
    const std::size_t axes = std::uniform_int_distribution<std::size_t>(1, 3)(rng);
    const double dt = uniform(rng, 1e-3, 2e-2);
    const std::size_t n = std::uniform_int_distribution<std::size_t>(2, 300)(rng);
    Trajectory cmd{uniform(rng, -1.0, 1.0), dt, {}};
    std::vector<ImpulseSequence> shapers;
    for (std::size_t a = 0; a < axes; ++a) {
      std::vector<double> v(n);
      for (double& x : v) x = uniform(rng, -1.0, 1.0);
      cmd.axes.push_back(v);
      shapers.push_back(random_sequence(rng).normalized());
    }
    for (DelayAlignment al : {DelayAlignment::kNone, DelayAlignment::kCentroid}) {
      SCOPED_TRACE(al == DelayAlignment::kNone ? "kNone" : "kCentroid");
      const std::vector<ImpulseSequence> aligned = align(shapers, al);
      const Trajectory out = apply(shapers, cmd, al);
      std::size_t longest = 0;
      for (const auto& s : aligned)
        longest =
            std::max(longest, static_cast<std::size_t>(std::ceil(s.last_time_s() / dt - 1e-9)));
      ASSERT_EQ(out.axis_count(), axes);
      EXPECT_EQ(out.t0_s, cmd.t0_s);
      EXPECT_EQ(out.dt_s, dt);
      for (std::size_t a = 0; a < axes; ++a) {
        SCOPED_TRACE("axis " + std::to_string(a));
        ASSERT_EQ(out.axes[a].size(), n + longest);
        const Signal single = apply(aligned[a], cmd.axis(a));
        for (std::size_t k = 0; k < out.axes[a].size(); ++k) {
          const double expect = k < single.size() ? single.values[k] : single.values.back();
          ASSERT_EQ(out.axes[a][k], expect) << "sample " << k;
        }
        // Unity gain: every axis ends at its final commanded value and starts at its first.
        EXPECT_NEAR(out.axes[a].back(), cmd.axes[a].back(), 1e-12);
        EXPECT_NEAR(out.axes[a].front(), cmd.axes[a].front(), 1e-12);
      }
    }
  }
}

TEST(ApplyPerAxis, CentroidAlignmentKeepsASlowDiagonalLineOnTheLine) {
  // A ramp convolved with a unity-gain shaper is the ramp delayed by the shaper's centroid
  // (sum A_i v (t - t_i) = v (t - centroid)); linear interpolation makes this exact. With
  // equal centroids both axes lag by the same time, so a 45-degree line stays on the line;
  // with kNone the axes lag by c_x and c_y and the point leaves the line by v |c_x - c_y| / 2.
  const double v = 0.2;  // m/s along the line
  const geometry::Path line =
      geometry::PathBuilder({0, 0}).line_to(Point(2.0, 2.0) / std::sqrt(2.0)).build();
  planner::TimingOptions o;
  o.law = planner::ConstantSpeed{v};
  const Trajectory cmd = planner::sample(planner::time_path(line, o), 200.0, 0.0);
  const std::vector<ImpulseSequence> shapers{zvd(1.0, 0.05), zvd(1.5, 0.05)};
  const double dc = shapers[0].centroid_s() - shapers[1].centroid_s();
  ASSERT_GT(dc, 0.1);
  const Point normal = Point(-1.0, 1.0) / std::sqrt(2.0);
  for (DelayAlignment al : {DelayAlignment::kCentroid, DelayAlignment::kNone}) {
    const Trajectory out = apply(shapers, cmd, al);
    const double expect = al == DelayAlignment::kCentroid ? 0.0 : v * dc / 2.0;
    // Mid-traversal (t in [2, 8] s of the 10 s line): every impulse sees the ramp.
    for (std::size_t k = 400; k <= 1600; ++k) {
      const double off = Point(out.axes[0][k], out.axes[1][k]).dot(normal);
      ASSERT_NEAR(std::abs(off), expect, 1e-12) << "sample " << k;
    }
    EXPECT_NEAR(out.axes[0].back(), line.end().x(), 1e-12);
    EXPECT_NEAR(out.axes[1].back(), line.end().y(), 1e-12);
  }
}

TEST(ApplyPerAxis, ShapedSquareEndsAtItsEndPoint) {
  planner::TimingOptions o;
  o.law = planner::ConstantSpeed{0.4};
  const geometry::Path sq =
      geometry::square(1.0, 0.5, geometry::Direction::kClockwise, {0.3, -0.2});
  const Trajectory cmd = planner::sample(planner::time_path(sq, o), 500.0, 0.0);
  const Trajectory out =
      apply({ei_undamped(1.0, 0.05), zvd(1.5, 0.05)}, cmd, DelayAlignment::kCentroid);
  EXPECT_NEAR(out.axes[0].back(), sq.end().x(), 1e-12);
  EXPECT_NEAR(out.axes[1].back(), sq.end().y(), 1e-12);
  EXPECT_NEAR(out.axes[0].front(), sq.start().x(), 1e-12);
  EXPECT_NEAR(out.axes[1].front(), sq.start().y(), 1e-12);
}

TEST(ApplyPerAxis, RejectsBadInputWithMessages) {
  const Trajectory cmd{0.0, 0.01, {{0.0, 1.0, 2.0}, {0.0, 1.0, 2.0}}};
  EXPECT_INVALID(apply(std::vector<ImpulseSequence>{zv(1.0, 0.0)}, cmd, DelayAlignment::kNone),
                 "shaping::apply: shapers has 1 sequences but the command has 2 axes");
  EXPECT_INVALID(apply(std::vector<ImpulseSequence>(3), cmd, DelayAlignment::kCentroid),
                 "shaping::apply: shapers has 3 sequences but the command has 2 axes");
  const Trajectory ragged{0.0, 0.01, {{0.0, 1.0, 2.0}, {0.0, 1.0}}};
  EXPECT_INVALID(apply(std::vector<ImpulseSequence>(2), ragged, DelayAlignment::kNone),
                 "shaping::apply: command.axes[1] has 2 samples; every axis must have 3");
  const Trajectory no_axes{0.0, 0.01, {}};
  EXPECT_INVALID(apply(std::vector<ImpulseSequence>{}, no_axes, DelayAlignment::kNone),
                 "shaping::apply: command has no axes; it needs at least 1");
}

}  // namespace
}  // namespace quell::shaping
