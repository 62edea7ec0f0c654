// Smoke test: CGAL 5.5 links and its 2-D polygon and straight-skeleton offset code work.
//
// The shape is the unit square [0, 1]^2 (unit: m) with a rectangular notch cut down from the
// top edge: x in [3/8, 5/8], y in [1/2, 1]. Every coordinate is a multiple of 1/8 and every
// offset distance a multiple of 1/32, so every product and sum in the shoelace area formula
// is exactly representable in binary64: the areas below are compared with EXPECT_EQ, not with
// a tolerance.
#include <cstddef>
#include <vector>

#include <gtest/gtest.h>
#include <boost/shared_ptr.hpp>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/create_offset_polygons_2.h>

namespace {

// Exact predicates (orientation, simplicity, side tests); constructions in double. This is the
// kernel CGAL recommends for building straight skeletons.
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_2;
using Polygon = CGAL::Polygon_2<Kernel>;

// Counter-clockwise: bottom edge, right edge, top edge up to the notch, down the notch,
// across its floor, up again, rest of the top edge.
Polygon notched_square() {
  Polygon p;
  p.push_back(Point(0.0, 0.0));
  p.push_back(Point(1.0, 0.0));
  p.push_back(Point(1.0, 1.0));
  p.push_back(Point(0.625, 1.0));
  p.push_back(Point(0.625, 0.5));
  p.push_back(Point(0.375, 0.5));
  p.push_back(Point(0.375, 1.0));
  p.push_back(Point(0.0, 1.0));
  return p;
}

// Inward offset by d of the notched square, by hand. Each edge moves inward by d and adjacent
// offset edges meet at a mitred corner (a straight-skeleton offset never rounds corners), so
// while both arms beside the notch survive (d < 3/16: each arm is 3/8 wide) the result is
// the square [d, 1 - d]^2 minus the widened notch [3/8 - d, 5/8 + d] x [1/2 - d, 1 - d]:
//   A(d) = (1 - 2 d)^2 - (1/4 + 2 d) * (1/2).
double hand_inset_area_two_arms(double d) {
  return (1.0 - 2.0 * d) * (1.0 - 2.0 * d) - (0.25 + 2.0 * d) * 0.5;
}

TEST(SmokeCgal, NotchedSquareIsSimpleCounterClockwiseWithExactArea) {
  const Polygon p = notched_square();
  ASSERT_EQ(p.size(), 8u);
  EXPECT_TRUE(p.is_simple());
  EXPECT_FALSE(p.is_convex());  // the notch makes two reflex vertices
  EXPECT_EQ(p.orientation(), CGAL::COUNTERCLOCKWISE);
  // 1 - (5/8 - 3/8) * (1 - 1/2) = 7/8, exact (see the file comment).
  EXPECT_EQ(p.area(), 0.875);

  // Side tests are exact predicates: inside the notch is outside the polygon.
  EXPECT_EQ(p.bounded_side(Point(0.5, 0.75)), CGAL::ON_UNBOUNDED_SIDE);
  EXPECT_EQ(p.bounded_side(Point(0.5, 0.25)), CGAL::ON_BOUNDED_SIDE);
  EXPECT_EQ(p.bounded_side(Point(0.625, 0.75)), CGAL::ON_BOUNDARY);

  Polygon reversed = p;
  reversed.reverse_orientation();
  EXPECT_EQ(reversed.orientation(), CGAL::CLOCKWISE);
  EXPECT_EQ(reversed.area(), -0.875);

  // A bow tie crosses itself.
  Polygon bow_tie;
  bow_tie.push_back(Point(0.0, 0.0));
  bow_tie.push_back(Point(1.0, 1.0));
  bow_tie.push_back(Point(1.0, 0.0));
  bow_tie.push_back(Point(0.0, 1.0));
  EXPECT_FALSE(bow_tie.is_simple());
}

TEST(SmokeCgal, StraightSkeletonInsetWhileBothArmsSurvive) {
  const double d = 1.0 / 16.0;  // m
  // CGAL 5.5 returns boost::shared_ptr here (6.x returns std::shared_ptr).
  const std::vector<boost::shared_ptr<Polygon>> offsets =
      CGAL::create_interior_skeleton_and_offset_polygons_2(d, notched_square());
  ASSERT_EQ(offsets.size(), 1u);
  const Polygon& inset = *offsets.front();
  EXPECT_EQ(inset.size(), 8u);  // same combinatorics as the input: mitred corners
  EXPECT_TRUE(inset.is_simple());
  EXPECT_EQ(inset.orientation(), CGAL::COUNTERCLOCKWISE);
  // (7/8)^2 - (3/8)(1/2) = 49/64 - 12/64 = 37/64 = 0.578125.
  EXPECT_EQ(hand_inset_area_two_arms(d), 0.578125);
  EXPECT_EQ(inset.area(), 0.578125);
  // The inset lies inside the original and keeps distance d from it: its notch floor corner.
  EXPECT_EQ(inset.bounded_side(Point(0.5, 0.4375 - 1.0 / 64.0)), CGAL::ON_BOUNDED_SIDE);
  EXPECT_EQ(inset.bounded_side(Point(0.5, 0.4375 + 1.0 / 64.0)), CGAL::ON_UNBOUNDED_SIDE);
}

TEST(SmokeCgal, StraightSkeletonInsetAfterTheArmsCollapse) {
  // Past d = 3/16 both arms beside the notch have shrunk to nothing; what remains is the band
  // under the notch floor, [d, 1 - d] x [d, 1/2 - d], until d = 1/4 where it vanishes too.
  const double d = 7.0 / 32.0;  // m
  const auto offsets = CGAL::create_interior_skeleton_and_offset_polygons_2(d, notched_square());
  ASSERT_EQ(offsets.size(), 1u);
  const Polygon& band = *offsets.front();
  EXPECT_EQ(band.size(), 4u);
  EXPECT_EQ(band.orientation(), CGAL::COUNTERCLOCKWISE);
  // (1 - 14/32) * (16/32 - 14/32) = (18/32)(2/32) = 36/1024 = 0.03515625.
  EXPECT_EQ(band.area(), 0.03515625);
  const CGAL::Bbox_2 box = band.bbox();
  EXPECT_EQ(box.xmin(), d);
  EXPECT_EQ(box.xmax(), 1.0 - d);
  EXPECT_EQ(box.ymin(), d);
  EXPECT_EQ(box.ymax(), 0.5 - d);

  // Deeper than the largest inscribed half-width (1/4): nothing is left.
  EXPECT_TRUE(CGAL::create_interior_skeleton_and_offset_polygons_2(0.3, notched_square()).empty());
}

}  // namespace
