// Unit tests of Segment: lines and arcs, lengths, points, tangents, projections, validation.
// Golden values are hand-computed from the definitions (exact up to rounding, tol 1e-12).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <variant>

#include "quell/core/units.hpp"
#include "quell/geometry/segment.hpp"
#include "quell_test/geometry.hpp"
#include "quell_test/message.hpp"

namespace quell::geometry {
namespace {

using quell_test::near;

constexpr double kTol = 1e-12;

TEST(Segment, LineLengthPointsTangentAndBox) {
  const Segment seg(Line{Point(1, 1), Point(4, 5)});
  EXPECT_FALSE(seg.is_arc());
  EXPECT_DOUBLE_EQ(seg.length_m(), 5.0);
  EXPECT_DOUBLE_EQ(seg.curvature_per_m(), 0.0);
  EXPECT_TRUE(near(seg.point_at(2.5), Point(2.5, 3.0), kTol));
  EXPECT_TRUE(near(seg.tangent_at(0.0), Point(0.6, 0.8), kTol));
  EXPECT_TRUE(near(seg.point_at(5.0), Point(4, 5), kTol));
  EXPECT_TRUE(near(seg.bounding_box().min, Point(1, 1), 0.0));
  EXPECT_TRUE(near(seg.bounding_box().max, Point(4, 5), 0.0));
  EXPECT_TRUE(near(seg.as_line().end, Point(4, 5), 0.0));
}

TEST(Segment, LineClosestInteriorAndBeyondEnds) {
  const Segment seg(Line{Point(0, 0), Point(2, 0)});
  SegmentProjection p = seg.closest(Point(0.5, -3));
  EXPECT_DOUBLE_EQ(p.s_m, 0.5);
  EXPECT_DOUBLE_EQ(p.distance_m, 3.0);
  EXPECT_TRUE(near(p.point, Point(0.5, 0), kTol));
  p = seg.closest(Point(-3, 4));  // before the start: 3-4-5 triangle to (0, 0)
  EXPECT_DOUBLE_EQ(p.s_m, 0.0);
  EXPECT_DOUBLE_EQ(p.distance_m, 5.0);
  p = seg.closest(Point(5, 4));  // beyond the end: 3-4-5 triangle to (2, 0)
  EXPECT_DOUBLE_EQ(p.s_m, 2.0);
  EXPECT_DOUBLE_EQ(p.distance_m, 5.0);
  EXPECT_TRUE(near(p.point, Point(2, 0), 0.0));
}

TEST(Segment, CounterClockwiseQuarterArc) {
  // Radius 2 around (1, 0), from angle 0 to pi/2: (3, 0) -> (1, 2).
  const Segment seg(Arc{Point(1, 0), 2.0, 0.0, kPi / 2});
  EXPECT_TRUE(seg.is_arc());
  EXPECT_NEAR(seg.length_m(), kPi, kTol);
  EXPECT_DOUBLE_EQ(seg.curvature_per_m(), 0.5);
  EXPECT_TRUE(near(seg.start(), Point(3, 0), kTol));
  EXPECT_TRUE(near(seg.end(), Point(1, 2), kTol));
  EXPECT_TRUE(near(seg.point_at(kPi / 2), Point(1 + std::sqrt(2.0), std::sqrt(2.0)), kTol));
  EXPECT_TRUE(near(seg.start_tangent(), Point(0, 1), kTol));
  EXPECT_TRUE(near(seg.end_tangent(), Point(-1, 0), kTol));
  EXPECT_TRUE(near(seg.bounding_box().min, Point(1, 0), kTol));
  EXPECT_TRUE(near(seg.bounding_box().max, Point(3, 2), kTol));
}

TEST(Segment, ClockwiseArcTangentCurvatureAndBoxThroughAxisExtremes) {
  // Radius 1 around the origin from angle pi/4 clockwise by pi: passes the +x extreme (1, 0).
  const Segment seg(Arc{Point(0, 0), 1.0, kPi / 4, -kPi});
  EXPECT_DOUBLE_EQ(seg.curvature_per_m(), -1.0);
  const double h = std::sqrt(0.5);
  EXPECT_TRUE(near(seg.start(), Point(h, h), kTol));
  EXPECT_TRUE(near(seg.end(), Point(-h, -h), kTol));
  EXPECT_TRUE(near(seg.start_tangent(), Point(h, -h), kTol));  // clockwise at 45 degrees
  EXPECT_TRUE(near(seg.point_at(kPi / 4), Point(1, 0), kTol));
  EXPECT_TRUE(near(seg.bounding_box().min, Point(-h, -1), kTol));
  EXPECT_TRUE(near(seg.bounding_box().max, Point(1, h), kTol));
}

TEST(Segment, ArcClosestInsideOutsideAndBeyondSweep) {
  const Segment seg(Arc{Point(0, 0), 1.0, 0.0, kPi / 2});  // (1, 0) -> (0, 1)
  SegmentProjection p = seg.closest(Point(2, 2));
  EXPECT_NEAR(p.s_m, kPi / 4, kTol);
  EXPECT_NEAR(p.distance_m, 2 * std::sqrt(2.0) - 1, kTol);
  p = seg.closest(Point(0.25, 0.25));  // inside the circle
  EXPECT_NEAR(p.distance_m, 1 - std::sqrt(0.125), kTol);
  p = seg.closest(Point(1, -1));  // past the start: nearest is the start (1, 0)
  EXPECT_DOUBLE_EQ(p.s_m, 0.0);
  EXPECT_NEAR(p.distance_m, 1.0, kTol);
  p = seg.closest(Point(-2, 0.5));  // past the end: nearest is the end (0, 1)
  EXPECT_NEAR(p.s_m, kPi / 2, kTol);
  EXPECT_NEAR(p.distance_m, std::hypot(2.0, 0.5), kTol);
  p = seg.closest(Point(0, 0));  // the centre: every point at distance r; the start wins
  EXPECT_DOUBLE_EQ(p.s_m, 0.0);
  EXPECT_DOUBLE_EQ(p.distance_m, 1.0);
}

TEST(Segment, FullCircleArcCoversEveryDirection) {
  const Segment seg(Arc{Point(0, 0), 1.0, 0.0, -kTwoPi});
  EXPECT_NEAR(seg.length_m(), kTwoPi, kTol);
  EXPECT_TRUE(near(seg.end(), seg.start(), 1e-15));
  const SegmentProjection p = seg.closest(Point(0, 3));  // clockwise from (1, 0): 3/4 turn
  EXPECT_NEAR(p.s_m, 1.5 * kPi, kTol);
  EXPECT_NEAR(p.distance_m, 2.0, kTol);
  EXPECT_TRUE(near(seg.bounding_box().min, Point(-1, -1), kTol));
  EXPECT_TRUE(near(seg.bounding_box().max, Point(1, 1), kTol));
}

TEST(Segment, ArcStaysAnArc) {
  const Arc arc{Point(1, 2), 0.5, 0.25, -1.0};
  const Segment seg(arc);
  ASSERT_TRUE(std::holds_alternative<Arc>(seg.geometry()));
  EXPECT_EQ(seg.as_arc().radius_m, 0.5);
  EXPECT_EQ(seg.as_arc().sweep_rad, -1.0);
  EXPECT_THROW((void)seg.as_line(), std::bad_variant_access);
}

TEST(Segment, RejectsBadInputWithMessages) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_INVALID(Segment(Line{Point(1, 1), Point(1, 1)}),
                 "geometry::Segment: line length_m = 0 m must be finite and > 0");
  EXPECT_INVALID(Segment(Line{Point(nan, 0), Point(1, 1)}),
                 "geometry::Segment: line start = (nan, 0) m must be finite");
  EXPECT_INVALID(Segment(Arc{Point(0, 0), 0.0, 0.0, 1.0}),
                 "geometry::Segment: radius_m = 0 m must be finite and > 0");
  EXPECT_INVALID(Segment(Arc{Point(0, 0), 1.0, 0.0, 0.0}),
                 "geometry::Segment: sweep_rad = 0 rad must be finite and 0 < |sweep_rad| <= 2 pi");
  EXPECT_INVALID(
      Segment(Arc{Point(0, 0), 1.0, 0.0, -7.0}),
      "geometry::Segment: sweep_rad = -7 rad must be finite and 0 < |sweep_rad| <= 2 pi");
  EXPECT_INVALID(Segment(Arc{Point(0, 0), 1.0, nan, 1.0}),
                 "geometry::Segment: start_angle_rad = nan rad must be finite");
  EXPECT_INVALID(
      Segment(Arc{Point(0, 0), 1.0, 0.0, nan}),
      "geometry::Segment: sweep_rad = nan rad must be finite and 0 < |sweep_rad| <= 2 pi");
  EXPECT_INVALID(Segment(Line{Point(0, 0), Point(0, 0)}, "planner::link"),
                 "planner::link: line length_m = 0 m must be finite and > 0");
  const Segment seg(Line{Point(0, 0), Point(2, 0)});
  EXPECT_INVALID(seg.point_at(2.5),
                 "geometry::Segment::point_at: s_m = 2.5 m must be finite and in [0, 2]");
  EXPECT_INVALID(seg.tangent_at(-1e-12),
                 "geometry::Segment::tangent_at: s_m = -1e-12 m must be finite and in [0, 2]");
}

}  // namespace
}  // namespace quell::geometry
