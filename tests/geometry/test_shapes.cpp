// Golden tests of the study shapes (DIGEST §4: unit circle and unit square, departure angle
// measured from the x axis) and of the raster scan. Expected values are written from the
// definitions with independent literals (cos 30 = sqrt(3)/2, sin 30 = 1/2); tol 1e-12.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "quell/core/units.hpp"
#include "quell/geometry/shapes.hpp"
#include "quell_test/geometry.hpp"
#include "quell_test/message.hpp"

namespace quell::geometry {
namespace {

using quell_test::near;

constexpr double kTol = 1e-12;
const double kC30 = std::sqrt(3.0) / 2;  // cos 30 degrees
constexpr double kS30 = 0.5;             // sin 30 degrees
constexpr double kDeg30 = kPi / 6;

TEST(Circle, UnitCircleAtZeroDepartureStartsBelowCentreHeadingAlongX) {
  const Path c = circle(1.0, 0.0);
  ASSERT_EQ(c.segments().size(), 1u);
  EXPECT_TRUE(c.segments()[0].is_arc());
  EXPECT_NEAR(c.length_m(), kTwoPi, kTol);
  EXPECT_TRUE(near(c.start(), Point(0, -1), kTol));
  EXPECT_TRUE(near(c.tangent_at(0), Point(1, 0), kTol));
  EXPECT_TRUE(c.is_closed());
  EXPECT_TRUE(c.corner_indices(1e-9).empty());
  EXPECT_FALSE(c.has_closing_corner(1e-9));
}

TEST(Circle, CounterClockwiseThirtyDegreeDepartureAtQuarterLengths) {
  const Path c = circle(1.0, kDeg30);
  const double q = kTwoPi / 4;
  // Start at angle 30 - 90 = -60 degrees; each quarter advances the angle by 90 degrees.
  const Point points[5] = {
      {kS30, -kC30}, {kC30, kS30}, {-kS30, kC30}, {-kC30, -kS30}, {kS30, -kC30}};
  const Point tangents[5] = {
      {kC30, kS30}, {-kS30, kC30}, {-kC30, -kS30}, {kS30, -kC30}, {kC30, kS30}};
  for (int k = 0; k <= 4; ++k) {
    SCOPED_TRACE(k);
    EXPECT_TRUE(near(c.point_at(k * q), points[k], kTol));
    EXPECT_TRUE(near(c.tangent_at(k * q), tangents[k], kTol));
  }
  EXPECT_DOUBLE_EQ(c.curvature_at(1.0), 1.0);
}

TEST(Circle, ClockwiseThirtyDegreeDepartureAtQuarterLengths) {
  const Path c = circle(1.0, kDeg30, Direction::kClockwise);
  const double q = kTwoPi / 4;
  // Start at angle 30 + 90 = 120 degrees; each quarter turns the angle back by 90 degrees.
  const Point points[5] = {
      {-kS30, kC30}, {kC30, kS30}, {kS30, -kC30}, {-kC30, -kS30}, {-kS30, kC30}};
  const Point tangents[5] = {
      {kC30, kS30}, {kS30, -kC30}, {-kC30, -kS30}, {-kS30, kC30}, {kC30, kS30}};
  for (int k = 0; k <= 4; ++k) {
    SCOPED_TRACE(k);
    EXPECT_TRUE(near(c.point_at(k * q), points[k], kTol));
    EXPECT_TRUE(near(c.tangent_at(k * q), tangents[k], kTol));
  }
  EXPECT_DOUBLE_EQ(c.curvature_at(1.0), -1.0);
  EXPECT_NEAR(c.segments()[0].as_arc().sweep_rad, -kTwoPi, 0.0);
}

TEST(Circle, RadiusAndCentreScaleAndShift) {
  const Path c = circle(0.5, 0.0, Direction::kCounterClockwise, Point(2, 3));
  EXPECT_NEAR(c.length_m(), kPi, kTol);
  EXPECT_TRUE(near(c.start(), Point(2, 2.5), kTol));
  EXPECT_TRUE(near(c.bounding_box().min, Point(1.5, 2.5), kTol));
  EXPECT_TRUE(near(c.bounding_box().max, Point(2.5, 3.5), kTol));
  EXPECT_NEAR(c.closest(Point(2, 3)).distance_m, 0.5, kTol);
}

TEST(Square, UnitSquareThirtyDegreesCounterClockwise) {
  const Path sq = square(1.0, kDeg30);
  ASSERT_EQ(sq.segments().size(), 4u);
  EXPECT_DOUBLE_EQ(sq.length_m(), 4.0);
  // Corners: sides in directions 30, 120, 210, 300 degrees from the origin.
  const Point corners[5] = {
      {0, 0}, {kC30, kS30}, {kC30 - kS30, kS30 + kC30}, {-kS30, kC30}, {0, 0}};
  for (int k = 0; k <= 4; ++k) {
    SCOPED_TRACE(k);
    EXPECT_TRUE(near(sq.point_at(k), corners[k], kTol));
  }
  EXPECT_TRUE(near(sq.tangent_at(0), Point(kC30, kS30), kTol));
  EXPECT_TRUE(near(sq.tangent_at(1), Point(-kS30, kC30), kTol));  // outgoing at a corner
  EXPECT_TRUE(near(sq.end(), sq.start(), 0.0));                   // closed exactly
  EXPECT_EQ(sq.corner_indices(1e-6), (std::vector<std::size_t>{1, 2, 3}));
  EXPECT_TRUE(sq.has_closing_corner(1e-6));
  for (std::size_t i = 1; i < 4; ++i) EXPECT_NEAR(sq.turn_angle_rad(i), kPi / 2, kTol);
  EXPECT_TRUE(near(sq.bounding_box().min, Point(-kS30, 0), kTol));
  EXPECT_TRUE(near(sq.bounding_box().max, Point(kC30, kS30 + kC30), kTol));
}

TEST(Square, ClockwiseTurnsRight) {
  const Path sq = square(2.0, 0.0, Direction::kClockwise, Point(1, 1));
  EXPECT_DOUBLE_EQ(sq.length_m(), 8.0);
  EXPECT_TRUE(near(sq.point_at(2), Point(3, 1), kTol));
  EXPECT_TRUE(near(sq.point_at(4), Point(3, -1), kTol));
  EXPECT_TRUE(near(sq.point_at(6), Point(1, -1), kTol));
  EXPECT_NEAR(sq.turn_angle_rad(2), -kPi / 2, kTol);
  EXPECT_EQ(sq.corner_indices(1e-6), (std::vector<std::size_t>{1, 2, 3}));
  // The centre is 1 m from every side; the nearest point is on the first side (smallest s).
  const PathProjection q = sq.closest(Point(2, 0));
  EXPECT_EQ(q.segment, 0u);
  EXPECT_NEAR(q.s_m, 1.0, kTol);
  EXPECT_NEAR(q.distance_m, 1.0, kTol);
}

TEST(Raster, LineCountLengthAndEndPoint) {
  // 2 x 1 at pitch 0.25: lines at 0, .25, .5, .75, 1 -> 5 lines, 4 step-overs.
  const Path r = raster(2.0, 1.0, 0.25);
  EXPECT_EQ(raster_line_count(2.0, 1.0, 0.25), 5u);
  EXPECT_EQ(r.segments().size(), 9u);
  EXPECT_NEAR(r.length_m(), 5 * 2.0 + 4 * 0.25, kTol);
  EXPECT_TRUE(near(r.end(), Point(2, 1), kTol));  // odd count: ends on the far side
  EXPECT_TRUE(near(r.point_at(2.0), Point(2, 0), kTol));
  EXPECT_TRUE(near(r.tangent_at(2.0), Point(0, 1), kTol));    // first step-over
  EXPECT_TRUE(near(r.tangent_at(2.25), Point(-1, 0), kTol));  // second line runs back
  EXPECT_EQ(r.corner_indices(1e-6), (std::vector<std::size_t>{1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_TRUE(near(r.bounding_box().max, Point(2, 1), kTol));
}

TEST(Raster, RoundingAndRotation) {
  // 0.3 / 0.1 = 2.9999999999999996 in binary: the 1e-9 allowance still gives 4 lines.
  EXPECT_EQ(raster_line_count(1.0, 0.3, 0.1), 4u);
  // 1 / 0.3 = 3.33: 4 lines, the last at 0.9; even count ends back on the origin side.
  const Path r = raster(1.0, 1.0, 0.3);
  EXPECT_EQ(r.segments().size(), 7u);
  EXPECT_TRUE(near(r.end(), Point(0, 0.9), kTol));
  // Rotated by 90 degrees from (1, 1): u = +y, v = -x; 5 lines end at origin + 1 v + 2 u.
  const Path rot = raster(2.0, 1.0, 0.25, kPi / 2, Point(1, 1));
  EXPECT_TRUE(near(rot.start(), Point(1, 1), 0.0));
  EXPECT_TRUE(near(rot.end(), Point(0, 3), kTol));
  EXPECT_NEAR(rot.length_m(), 11.0, kTol);
  // Pitch equal to the height: two lines.
  EXPECT_EQ(raster(1.0, 0.5, 0.5).segments().size(), 3u);
}

TEST(Shapes, RejectBadInputWithMessages) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_INVALID(circle(0.0, 0.0), "geometry::circle: radius_m = 0 m must be finite and > 0");
  EXPECT_INVALID(circle(nan, 0.0), "geometry::circle: radius_m = nan m must be finite and > 0");
  EXPECT_INVALID(circle(1.0, inf),
                 "geometry::circle: departure_angle_rad = inf rad must be finite");
  EXPECT_INVALID(circle(1.0, 0.0, Direction::kClockwise, Point(nan, 1)),
                 "geometry::circle: center = (nan, 1) m must be finite");
  EXPECT_INVALID(square(-1.0, 0.0), "geometry::square: side_m = -1 m must be finite and > 0");
  EXPECT_INVALID(square(1.0, nan),
                 "geometry::square: departure_angle_rad = nan rad must be finite");
  EXPECT_INVALID(raster(1.0, 1.0, 2.0),
                 "geometry::raster: pitch_m = 2 m must be <= height_m = 1 m");
  EXPECT_INVALID(raster(0.0, 1.0, 0.5), "geometry::raster: width_m = 0 m must be finite and > 0");
  EXPECT_INVALID(raster(1.0, inf, 0.5),
                 "geometry::raster: height_m = inf m must be finite and > 0");
  EXPECT_INVALID(raster(1.0, 1.0, 0.0), "geometry::raster: pitch_m = 0 m must be finite and > 0");
  EXPECT_INVALID(raster(1.0, 1.0, 0.5, nan),
                 "geometry::raster: angle_rad = nan rad must be finite");
  EXPECT_INVALID(raster(1.0, 1.0, 1e-7),
                 "geometry::raster: height_m / pitch_m = 1e+07 gives more than 1000000 lines");
}

}  // namespace
}  // namespace quell::geometry
