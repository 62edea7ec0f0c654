// PathIndex against Path::closest (brute force over all segments): identical answers for
// seeded random paths of lines and arcs and query points near and far.

#include <gtest/gtest.h>

#include <cstdint>
#include <random>

#include "quell/core/units.hpp"
#include "quell/geometry/path_index.hpp"
#include "quell/geometry/shapes.hpp"
#include "quell_test/seeded.hpp"

namespace quell::geometry {
namespace {

using quell_test::uniform;

// A random walk of n lines and arcs (may self-intersect, many near-ties).
Path random_walk(std::mt19937& rng, int n) {
  PathBuilder b(Point(uniform(rng, -1, 1), uniform(rng, -1, 1)));
  double heading = uniform(rng, -kPi, kPi);
  for (int k = 0; k < n; ++k) {
    const double len = uniform(rng, 0.001, 0.05);
    if (uniform(rng, 0, 1) < 0.6) {
      b.line_to(b.current() + len * Point(std::cos(heading), std::sin(heading)));
    } else {
      const double sweep = uniform(rng, 0.05, 5.0) * (uniform(rng, 0, 1) < 0.5 ? 1 : -1);
      const double side = sweep > 0 ? 1.0 : -1.0;
      b.arc(b.current() + side * len * Point(-std::sin(heading), std::cos(heading)), sweep);
      heading += sweep;
    }
    heading += uniform(rng, -1.0, 1.0);
  }
  return b.build();
}

TEST(PathIndex, SeededQueriesEqualBruteForce) {
  constexpr std::uint32_t kSeed = 880011;
  for (int c = 0; c < 30; ++c) {
    SCOPED_TRACE(quell_test::trace("path index", kSeed, c));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(c));
    const Path path = random_walk(rng, std::uniform_int_distribution<int>(1, 3000)(rng));
    const PathIndex index(path, uniform(rng, 0.5, 8.0));
    const BoundingBox& b = path.bounding_box();
    for (int q = 0; q < 300; ++q) {
      // Near the path, anywhere in its box, and far outside it.
      Point p;
      const double mode = uniform(rng, 0, 1);
      if (mode < 0.5) {
        p = path.point_at(uniform(rng, 0, path.length_m())) +
            Point(uniform(rng, -0.01, 0.01), uniform(rng, -0.01, 0.01));
      } else if (mode < 0.9) {
        p = Point(uniform(rng, b.min.x(), b.max.x()), uniform(rng, b.min.y(), b.max.y()));
      } else {
        p = Point(uniform(rng, -20, 20), uniform(rng, -20, 20));
      }
      const PathProjection want = path.closest(p);
      const PathProjection got = index.closest(p);
      ASSERT_EQ(got.segment, want.segment);
      ASSERT_EQ(got.s_m, want.s_m);
      ASSERT_EQ(got.distance_m, want.distance_m);
      ASSERT_EQ(got.point, want.point);
    }
  }
}

// The hinted query gives the same answer as Path::closest for any hint: samples in path
// order hinted with the previous answer (the contour-error use), random hints, and hints past
// the end (ignored). Closed loops of arcs (circles) make exact ties likely.
TEST(PathIndex, HintedQueriesEqualBruteForce) {
  constexpr std::uint32_t kSeed = 880077;
  for (int c = 0; c < 20; ++c) {
    SCOPED_TRACE(quell_test::trace("hinted path index", kSeed, c));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(c));
    const Path path = c % 5 == 4
                          ? circle(uniform(rng, 0.01, 0.1), uniform(rng, -kPi, kPi))
                          : random_walk(rng, std::uniform_int_distribution<int>(1, 3000)(rng));
    const PathIndex index(path, uniform(rng, 0.5, 8.0));
    const std::size_t n = path.segments().size();
    std::size_t hint = 0;
    for (int q = 0; q < 400; ++q) {
      const double s = path.length_m() * q / 400.0;
      const Point p =
          path.point_at(s) + Point(uniform(rng, -0.01, 0.01), uniform(rng, -0.01, 0.01));
      const PathProjection want = path.closest(p);
      const std::size_t random_hint = std::uniform_int_distribution<std::size_t>(0, n + 2)(rng);
      for (const std::size_t h : {hint, random_hint}) {
        const PathProjection got = index.closest(p, h);
        ASSERT_EQ(got.segment, want.segment) << "hint " << h;
        ASSERT_EQ(got.s_m, want.s_m);
        ASSERT_EQ(got.distance_m, want.distance_m);
        ASSERT_EQ(got.point, want.point);
      }
      hint = want.segment;
    }
  }
}

// A dense spiral of 2000 short lines and arcs (the contour-error case): queries near it read
// their cell's candidate list (the fast path), and every answer equals brute force, also for
// points exactly on cell borders and corners and for the hinted query.
TEST(PathIndex, CandidateListsAnswerNearQueriesExactly) {
  constexpr std::uint32_t kSeed = 880123;
  PathBuilder b({0.01, 0.0});
  for (int k = 0; k < 1000; ++k) {
    const double a = 0.05 * k;
    const double r = 0.01 + 0.00005 * k;
    b.line_to(b.current() + 0.0004 * Point(-std::sin(a), std::cos(a)));
    b.arc(b.current() - 0.5 * r * Point(std::cos(a), std::sin(a)), 0.02);
  }
  const Path path = b.build();
  std::mt19937 rng(kSeed);
  for (const double cell : {0.5, 1.0, 2.0, 4.0}) {
    SCOPED_TRACE(quell_test::trace("candidate lists", kSeed, static_cast<int>(cell * 10)));
    const PathIndex index(path, cell);
    int from_list = 0, queries = 0;
    std::size_t hint = 0;
    for (int q = 0; q < 2000; ++q) {
      Point p = path.point_at(uniform(rng, 0, path.length_m())) +
                Point(uniform(rng, -5e-4, 5e-4), uniform(rng, -5e-4, 5e-4));
      if (q % 4 == 1) {  // snapped onto a cell border, q % 8 == 1 onto a corner
        const Point g = (p - index.origin()) / index.cell_m();
        p.x() = index.origin().x() + std::round(g.x()) * index.cell_m();
        if (q % 8 == 1) p.y() = index.origin().y() + std::round(g.y()) * index.cell_m();
      }
      ++queries;
      from_list += index.answers_from_list(p) ? 1 : 0;
      const PathProjection want = path.closest(p);
      for (const PathProjection& got : {index.closest(p), index.closest(p, hint)}) {
        ASSERT_EQ(got.segment, want.segment) << "query " << q;
        ASSERT_EQ(got.s_m, want.s_m);
        ASSERT_EQ(got.distance_m, want.distance_m);
        ASSERT_EQ(got.point, want.point);
      }
      hint = want.segment;
    }
    // Within 0.7 mm of the path nearly every query takes the list (the fast path).
    EXPECT_GE(from_list, queries * 95 / 100) << "cell " << cell;
  }
  // Far outside the grid: the ring search, still exact.
  const PathIndex index(path);
  const Point far(1.0, -2.0);
  EXPECT_FALSE(index.answers_from_list(far));
  EXPECT_EQ(index.closest(far).segment, path.closest(far).segment);
  for (const std::size_t hint : {std::size_t{0}, std::size_t{700}, path.segments().size()}) {
    const PathProjection got = index.closest(far, hint), want = path.closest(far);
    EXPECT_EQ(got.segment, want.segment);
    EXPECT_EQ(got.s_m, want.s_m);
    EXPECT_EQ(got.distance_m, want.distance_m);
  }
}

TEST(PathIndex, SingleSegmentAndDegenerateBoxes) {
  const Path line = PathBuilder({0, 0}).line_to({1, 0}).build();  // zero-height box
  const PathIndex index(line);
  EXPECT_DOUBLE_EQ(index.closest({0.5, 2}).distance_m, 2.0);
  const Path c = circle(0.5, 0.0);
  EXPECT_DOUBLE_EQ(PathIndex(c).closest({0, 0}).distance_m, c.closest({0, 0}).distance_m);
}

}  // namespace
}  // namespace quell::geometry
