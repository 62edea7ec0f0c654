// Unit tests of Path and PathBuilder: joins, arc-length lookup, projections, corners.
// Golden values are hand-computed from the definitions (tol 1e-12 unless stated).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "quell/core/units.hpp"
#include "quell/geometry/path.hpp"
#include "quell_test/geometry.hpp"
#include "quell_test/message.hpp"

namespace quell::geometry {
namespace {

using quell_test::near;

constexpr double kTol = 1e-12;

// (0,0) -> (1,0), quarter arc left around (1,1) to (2,1), line up to (2,3): a slot-like path
// with tangent joints at s = 1 and s = 1 + pi/2.
Path line_arc_line() {
  return PathBuilder(Point(0, 0))
      .line_to(Point(1, 0))
      .arc(Point(1, 1), kPi / 2)
      .line_to(Point(2, 3))
      .build();
}

TEST(Path, BuilderJoinsSegmentsAndSumsLength) {
  const Path p = line_arc_line();
  ASSERT_EQ(p.segments().size(), 3u);
  EXPECT_TRUE(p.segments()[1].is_arc());
  EXPECT_NEAR(p.length_m(), 1 + kPi / 2 + 2, kTol);
  EXPECT_TRUE(near(p.start(), Point(0, 0), 0.0));
  EXPECT_TRUE(near(p.end(), Point(2, 3), 0.0));
  EXPECT_TRUE(near(p.segments()[1].end(), Point(2, 1), kTol));
  EXPECT_FALSE(p.is_closed());
  EXPECT_NEAR(p.segment_start_s_m(2), 1 + kPi / 2, kTol);
  EXPECT_TRUE(near(p.bounding_box().min, Point(0, 0), kTol));
  EXPECT_TRUE(near(p.bounding_box().max, Point(2, 3), kTol));
}

TEST(Path, LocateAssignsJointsToTheSegmentStartingThere) {
  const Path p = line_arc_line();
  PathLocation loc = p.locate(1.0);
  EXPECT_EQ(loc.segment, 1u);
  EXPECT_DOUBLE_EQ(loc.s_m, 0.0);
  loc = p.locate(0.5);
  EXPECT_EQ(loc.segment, 0u);
  EXPECT_DOUBLE_EQ(loc.s_m, 0.5);
  loc = p.locate(p.length_m());
  EXPECT_EQ(loc.segment, 2u);
  EXPECT_NEAR(loc.s_m, 2.0, kTol);
  loc = p.locate(0.0);
  EXPECT_EQ(loc.segment, 0u);
  EXPECT_DOUBLE_EQ(loc.s_m, 0.0);
}

TEST(Path, PointTangentAndCurvatureAlongLineArcLine) {
  const Path p = line_arc_line();
  const double h = std::sqrt(0.5);
  EXPECT_TRUE(near(p.point_at(0.5), Point(0.5, 0), kTol));
  EXPECT_TRUE(near(p.point_at(1 + kPi / 4), Point(1 + h, 1 - h), kTol));
  EXPECT_TRUE(near(p.tangent_at(1 + kPi / 4), Point(h, h), kTol));
  EXPECT_DOUBLE_EQ(p.curvature_at(1 + kPi / 4), 1.0);
  EXPECT_DOUBLE_EQ(p.curvature_at(0.5), 0.0);
  EXPECT_TRUE(near(p.point_at(p.length_m()), Point(2, 3), kTol));
  EXPECT_TRUE(near(p.tangent_at(p.length_m()), Point(0, 1), kTol));
}

TEST(Path, ClosestPicksTheNearestSegmentAndReportsPathArcLength) {
  const Path p = line_arc_line();
  PathProjection q = p.closest(Point(3, 2));  // nearest: (2, 2) on the last line
  EXPECT_EQ(q.segment, 2u);
  EXPECT_NEAR(q.s_m, 1 + kPi / 2 + 1, kTol);
  EXPECT_NEAR(q.distance_m, 1.0, kTol);
  EXPECT_TRUE(near(q.point, Point(2, 2), kTol));
  q = p.closest(Point(1, 1));  // arc centre: distance 1 to the whole arc and to (1, 0)
  EXPECT_NEAR(q.distance_m, 1.0, kTol);
  EXPECT_EQ(q.segment, 0u);  // tie at the joint resolves to the smallest s
  EXPECT_NEAR(q.s_m, 1.0, kTol);
  q = p.closest(Point(-1, -1));
  EXPECT_EQ(q.segment, 0u);
  EXPECT_DOUBLE_EQ(q.s_m, 0.0);
  EXPECT_NEAR(q.distance_m, std::sqrt(2.0), kTol);
}

TEST(Path, CornerIndicesAndTurnAngles) {
  // Tangent joints at 1 and 2; a 90 degree left corner at 3 and a reversal at 4.
  const Path p = PathBuilder(Point(0, 0))
                     .line_to(Point(1, 0))
                     .arc(Point(1, 1), kPi / 2)
                     .line_to(Point(2, 2))
                     .line_to(Point(1, 2))
                     .line_to(Point(1.5, 2))
                     .build();
  EXPECT_NEAR(p.turn_angle_rad(1), 0.0, kTol);
  EXPECT_NEAR(p.turn_angle_rad(2), 0.0, kTol);
  EXPECT_NEAR(p.turn_angle_rad(3), kPi / 2, kTol);
  EXPECT_NEAR(std::abs(p.turn_angle_rad(4)), kPi, kTol);
  EXPECT_EQ(p.corner_indices(1e-6), (std::vector<std::size_t>{3, 4}));
  EXPECT_EQ(p.corner_indices(kPi / 2 + 1e-6), (std::vector<std::size_t>{4}));
  EXPECT_FALSE(p.has_closing_corner(1e-6));
}

TEST(Path, ArcToSweepsInTheRequestedDirectionAndClosesFullCircles) {
  const Path ccw = PathBuilder(Point(1, 0)).arc_to(Point(0, 1), Point(0, 0)).build();
  EXPECT_NEAR(ccw.length_m(), kPi / 2, kTol);
  const Path cw =
      PathBuilder(Point(1, 0)).arc_to(Point(0, 1), Point(0, 0), Direction::kClockwise).build();
  EXPECT_NEAR(cw.length_m(), 1.5 * kPi, kTol);
  EXPECT_NEAR(cw.segments()[0].as_arc().sweep_rad, -1.5 * kPi, kTol);
  EXPECT_TRUE(near(cw.point_at(kPi / 2), Point(0, -1), kTol));
  const Path full = PathBuilder(Point(2, 0)).arc_to(Point(2, 0), Point(1, 0)).build();
  EXPECT_NEAR(full.length_m(), kTwoPi, kTol);
  EXPECT_TRUE(full.is_closed());
  EXPECT_FALSE(full.has_closing_corner(1e-9));
}

TEST(Path, FromSegmentsAcceptsJoinsWithinToleranceOnly) {
  const Segment a(Line{Point(0, 0), Point(1, 0)});
  const Segment b(Line{Point(1 + 0.5e-9, 0), Point(1, 1)});
  EXPECT_NO_THROW((void)Path::from_segments({a, b}));
  const Segment c(Line{Point(1, 0.5), Point(1, 1)});
  EXPECT_INVALID(Path::from_segments({a, a, c}),
                 "geometry::Path::from_segments: segment 1 starts 1 m from the end of segment 0 "
                 "(tolerance 1e-09 m)");
  EXPECT_INVALID(Path::from_segments({a, c}),
                 "geometry::Path::from_segments: segment 1 starts 0.5 m from the end of segment 0 "
                 "(tolerance 1e-09 m)");
  EXPECT_INVALID(Path::from_segments({}),
                 "geometry::Path::from_segments: segments.size() = 0 must be >= 1");
}

TEST(Path, RejectsOutOfRangeQueriesWithMessages) {
  const Path p = PathBuilder(Point(0, 0)).line_to(Point(3, 0)).line_to(Point(3, 1)).build();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_INVALID(p.point_at(4.5),
                 "geometry::Path::point_at: s_m = 4.5 m must be finite and in [0, 4]");
  EXPECT_INVALID(p.tangent_at(-0.25),
                 "geometry::Path::tangent_at: s_m = -0.25 m must be finite and in [0, 4]");
  EXPECT_INVALID(p.locate(nan), "geometry::Path::locate: s_m = nan m must be finite and in [0, 4]");
  EXPECT_INVALID(p.curvature_at(5),
                 "geometry::Path::curvature_at: s_m = 5 m must be finite and in [0, 4]");
  EXPECT_INVALID(p.corner_indices(-0.1),
                 "geometry::Path::corner_indices: angle_tol_rad = -0.1 rad must be finite and in "
                 "[0, 3.141592653589793)");
  EXPECT_INVALID(p.turn_angle_rad(0), "geometry::Path::turn_angle_rad: i = 0 must be in [1, 2)");
  EXPECT_INVALID(p.segment_start_s_m(2),
                 "geometry::Path::segment_start_s_m: i = 2 must be < segment count 2");
  EXPECT_INVALID(p.is_closed(-1),
                 "geometry::Path::is_closed: tol_m = -1 m must be finite and >= 0");
}

TEST(PathBuilder, RejectsBadInputWithMessages) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_INVALID(PathBuilder(Point(0, 0)).build(),
                 "geometry::PathBuilder::build: segment count = 0 must be >= 1");
  EXPECT_INVALID(PathBuilder(Point(inf, 0)),
                 "geometry::PathBuilder: start = (inf, 0) m must be finite");
  EXPECT_INVALID(PathBuilder(Point(1, 1)).line_to(Point(1, 1)),
                 "geometry::PathBuilder::line_to: line length_m = 0 m must be finite and > 0");
  EXPECT_INVALID(PathBuilder(Point(1, 1)).arc(Point(1, 1), 1.0),
                 "geometry::PathBuilder::arc: radius_m (|current - center|) = 0 m must be finite "
                 "and > 0");
  EXPECT_INVALID(
      PathBuilder(Point(1, 0)).arc(Point(0, 0), 10.0),
      "geometry::PathBuilder::arc: sweep_rad = 10 rad must be finite and 0 < |sweep_rad| "
      "<= 2 pi");
  EXPECT_INVALID(
      PathBuilder(Point(1, 0)).arc_to(Point(0, 2), Point(0, 0)),
      "geometry::PathBuilder::arc_to: |end - center| differs from |current - center| = 1 "
      "m by 1 m (tolerance 1e-09 m)");
}

}  // namespace
}  // namespace quell::geometry
