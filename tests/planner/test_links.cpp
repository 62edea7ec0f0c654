// Collision queries (FCL) cross-checked against exact 2-D footprint distances, and planned links
// (OMPL) checked for collision-freedom by that independent oracle, for reproducibility, for
// start/goal validation and for "no solution".

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "quell/planner/links.hpp"
#include "quell_test/footprint.hpp"
#include "quell_test/message.hpp"
#include "quell_test/seeded.hpp"

namespace {

using quell::geometry::Point;
using quell::planner::CollisionWorld;
using quell::planner::Fixture;
using quell::planner::LinkOptions;
using quell::planner::LinkPlanner;
using quell::planner::TriangleMesh;
using quell_test::footprint_distance;
using quell_test::oracle_distance;
using quell_test::uniform;
using ::testing::HasSubstr;

constexpr double kTool = 0.005;      // m, tool radius
constexpr double kClearance = 5e-4;  // m
constexpr double kTable = 0.5;       // m, fixtures lie in [0, kTable]^2
// FCL's convex solvers decide touching cases to about this (measured below), m.
constexpr double kFclTolerance = 1e-6;

// A prism over a random triangle around c (radius 10-40 mm), from z = 0 to 30 mm: 6 vertices,
// 8 triangles (two caps and three sides).
Fixture random_prism(std::mt19937& rng, const Point& c, const std::string& name) {
  TriangleMesh m;
  const double a0 = uniform(rng, 0, 2 * M_PI);
  for (int k = 0; k < 3; ++k) {
    const double a = a0 + k * 2 * M_PI / 3 + uniform(rng, -0.5, 0.5);
    const double r = uniform(rng, 0.01, 0.04);
    m.vertices.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a), 0.0);
  }
  for (int k = 0; k < 3; ++k) m.vertices.push_back(m.vertices[k] + Eigen::Vector3d(0, 0, 0.03));
  m.triangles = {{0, 2, 1}, {3, 4, 5}, {0, 1, 4}, {0, 4, 3},
                 {1, 2, 5}, {1, 5, 4}, {2, 0, 3}, {2, 3, 5}};
  return Fixture{name, std::move(m)};
}

// n fixtures on the table: even indices boxes (10-60 mm sides), odd ones prisms.
std::vector<Fixture> random_fixtures(std::mt19937& rng, int n) {
  std::vector<Fixture> out;
  for (int i = 0; i < n; ++i) {
    const Point c(uniform(rng, 0.05, kTable - 0.05), uniform(rng, 0.05, kTable - 0.05));
    if (i % 2 == 0) {
      const Point half(uniform(rng, 0.005, 0.03), uniform(rng, 0.005, 0.03));
      out.push_back(quell::planner::box_fixture("box" + std::to_string(i), c - half, c + half));
    } else {
      out.push_back(random_prism(rng, c, "prism" + std::to_string(i)));
    }
  }
  return out;
}

// A point whose exact distance to every fixture exceeds `margin`.
Point random_free_point(std::mt19937& rng, const std::vector<Fixture>& fixtures, double margin) {
  for (;;) {
    const Point p(uniform(rng, 0.0, kTable), uniform(rng, 0.0, kTable));
    if (oracle_distance(fixtures, p, p) > margin) return p;
  }
}

TEST(CollisionWorld, AgreesWithExactFootprintDistances) {
  constexpr std::uint32_t kSeed = 6100;
  int free_cases = 0, hit_cases = 0, near_cases = 0;
  for (int c = 0; c < 20; ++c) {
    SCOPED_TRACE(quell_test::trace("collision cross-check", kSeed, c));
    std::mt19937 rng(kSeed + c);
    const auto fixtures = random_fixtures(rng, 20);
    const CollisionWorld world(fixtures, kTool, kClearance);
    const double r = world.check_radius_m();
    for (int q = 0; q < 200; ++q) {
      const Point a(uniform(rng, 0, kTable), uniform(rng, 0, kTable));
      // Half the queries are points, half segments up to 0.2 m long.
      const Point b =
          q % 2 == 0 ? a : Point(a + Point(uniform(rng, -0.2, 0.2), uniform(rng, -0.2, 0.2)));
      const double d = oracle_distance(fixtures, a, b);
      const auto hit = world.first_collision(a, b);
      if (d > r + kFclTolerance) {
        ASSERT_FALSE(hit) << "exact distance " << d << " m > " << r << " m, but FCL reports "
                          << fixtures[*hit].name << " at query " << q;
        ++free_cases;
      } else if (d < r - kFclTolerance) {
        ASSERT_TRUE(hit) << "exact distance " << d << " m < " << r << " m, but FCL reports free"
                         << " at query " << q;
        // The fixture named is one the tool really reaches.
        EXPECT_LE(footprint_distance(a, b, fixtures[*hit]), r + kFclTolerance);
        ++hit_cases;
      } else {
        ++near_cases;
      }
    }
  }
  EXPECT_GT(free_cases, 500);
  EXPECT_GT(hit_cases, 500);
  EXPECT_LT(near_cases, 5);
}

TEST(CollisionWorld, TouchingIsDecidedWithinTheStatedTolerance) {
  // A box [0.1, 0.2] x [0.1, 0.2] and the tool approaching its faces, edges and corners: free at
  // check radius + 2 um, hit at check radius - 2 um, for points and for segments that graze.
  const auto box = quell::planner::box_fixture("box", Point(0.1, 0.1), Point(0.2, 0.2));
  const CollisionWorld world({box}, kTool, kClearance);
  const double r = world.check_radius_m();
  for (const double eps : {2e-6, -2e-6}) {
    const bool want_free = eps > 0;
    const double g = r + eps;
    const Point face(0.2 + g, 0.15), corner(0.2 + g / std::sqrt(2.0), 0.2 + g / std::sqrt(2.0));
    EXPECT_EQ(world.is_free(face), want_free) << eps;
    EXPECT_EQ(world.is_free(corner), want_free) << eps;
    // Segments parallel to a face, and one whose middle comes closest to the corner.
    EXPECT_EQ(world.is_free(Point(0.2 + g, 0.0), Point(0.2 + g, 0.3)), want_free) << eps;
    EXPECT_EQ(world.is_free(Point(0.0, 0.1 - g), Point(0.3, 0.1 - g)), want_free) << eps;
    const Point dir(1, -1);
    EXPECT_EQ(world.is_free(corner - 0.05 * dir, corner + 0.05 * dir), want_free) << eps;
  }
}

TEST(CollisionWorld, ToolInsideAClosedMeshCollides) {
  // FCL treats a mesh as a triangle soup; the tall tool column still reaches the top and bottom
  // faces of a solid it stands inside (docs/links.md), so the inside counts as a hit.
  std::mt19937 rng(1);
  const Fixture prism = random_prism(rng, Point(0.25, 0.25), "prism");
  const CollisionWorld world({prism}, 0.001, 0.0);
  EXPECT_EQ(world.first_collision(Point(0.25, 0.25)), std::optional<std::size_t>(0));
  EXPECT_EQ(quell_test::footprint_distance(Point(0.25, 0.25), Point(0.25, 0.25), prism), 0.0);
}

TEST(CollisionWorld, RejectsBadTools) {
  EXPECT_INVALID(CollisionWorld({}, 0.0, 0.0),
                 "planner::CollisionWorld: tool_radius_m = 0 m must be finite and > 0");
  EXPECT_INVALID(CollisionWorld({}, 0.01, -1e-3),
                 "planner::CollisionWorld: clearance_m = -0.001 m must be finite and >= 0");
  EXPECT_INVALID(CollisionWorld({}, 0.01, 0).is_free(Point(NAN, 0)),
                 "planner::CollisionWorld::first_collision: p = (nan, 0) m must be finite");
}

// Every line of the link is at least the tool radius (exactly) and the check radius (to FCL's
// tolerance) from every fixture, the ends are the requested points, all inside the bounds.
void expect_collision_free(const std::vector<Fixture>& fixtures, const quell::planner::Link& link,
                           const Point& from, const Point& to) {
  const auto v = quell::planner::polyline_vertices(link.path);
  ASSERT_GE(v.size(), 2u);
  EXPECT_EQ(v.front(), from);
  EXPECT_EQ(v.back(), to);
  for (std::size_t i = 0; i + 1 < v.size(); ++i) {
    const double d = oracle_distance(fixtures, v[i], v[i + 1]);
    ASSERT_GT(d, kTool) << "line " << i << " of " << v.size() - 1 << " collides";
    ASSERT_GE(d, kTool + kClearance - kFclTolerance) << "line " << i << " within the clearance";
    for (const Point& p : {v[i], v[i + 1]}) {
      EXPECT_GE(p.x(), link.bounds.min.x());
      EXPECT_LE(p.x(), link.bounds.max.x());
      EXPECT_GE(p.y(), link.bounds.min.y());
      EXPECT_LE(p.y(), link.bounds.max.y());
    }
  }
}

void plan_random_links(LinkPlanner planner, std::uint32_t seed, int cases, int min_planned) {
  int planned = 0, straight = 0, unsolved = 0;
  for (int c = 0; c < cases; ++c) {
    SCOPED_TRACE(quell_test::trace("random links", seed, c));
    std::mt19937 rng(seed + c);
    const auto fixtures = random_fixtures(rng, 20);
    const CollisionWorld world(fixtures, kTool, kClearance);
    const Point from = random_free_point(rng, fixtures, world.check_radius_m() + 1e-4);
    const Point to = random_free_point(rng, fixtures, world.check_radius_m() + 1e-4);
    LinkOptions o;
    o.planner = planner;
    o.seed = seed + c;
    o.max_iterations = planner == LinkPlanner::kBitStar ? 3000 : 20000;
    const auto link = quell::planner::plan_link(world, from, to, o);
    if (!link) {
      // A goal walled in by random fixtures: allowed, but then the reason must say so.
      EXPECT_THAT(link.error().reason, HasSubstr("found no collision-free link"));
      ++unsolved;
      continue;
    }
    expect_collision_free(fixtures, *link, from, to);
    if (link->method == "straight") {
      ++straight;
      EXPECT_EQ(link->path.segments().size(), 1u);
    } else {
      ++planned;
      EXPECT_EQ(link->method, quell::planner::link_planner_name(planner));
      EXPECT_LE(link->iterations, o.max_iterations + 1);
      // Blocked straight line: the oracle agrees it was blocked.
      EXPECT_LE(oracle_distance(fixtures, from, to), world.check_radius_m() + kFclTolerance);
    }
  }
  EXPECT_GE(planned, min_planned) << "straight " << straight;
  // For the XML report (--gtest_output=xml): how the cases split.
  ::testing::Test::RecordProperty("planned", planned);
  ::testing::Test::RecordProperty("straight", straight);
  ::testing::Test::RecordProperty("unsolved", unsolved);
}

TEST(PlanLink, RrtConnectLinksAmongTwentyFixturesAreCollisionFree) {
  plan_random_links(LinkPlanner::kRrtConnect, 7300, 40, 20);
}

TEST(PlanLink, BitStarLinksAmongTwentyFixturesAreCollisionFree) {
  plan_random_links(LinkPlanner::kBitStar, 8300, 8, 4);
}

// Two clamps side by side with a gap the tool cannot pass: the link goes around.
std::vector<Fixture> two_clamps() {
  return {quell::planner::box_fixture("clamp-left", Point(0.10, 0.00), Point(0.14, 0.20)),
          quell::planner::box_fixture("clamp-right", Point(0.145, 0.00), Point(0.20, 0.20))};
}

TEST(PlanLink, SameSeedSamePathWhateverCameBefore) {
  const auto fixtures = two_clamps();
  const CollisionWorld world(fixtures, kTool, kClearance);
  const Point from(0.05, 0.10), to(0.25, 0.10);
  for (const LinkPlanner planner : {LinkPlanner::kRrtConnect, LinkPlanner::kBitStar}) {
    LinkOptions o;
    o.planner = planner;
    o.seed = 42;
    o.max_iterations = 2000;
    const auto first = quell::planner::plan_link(world, from, to, o);
    ASSERT_TRUE(first) << first.error().reason;
    EXPECT_NE(first->method, "straight");
    // Other planning in between (other seed, other planner) must not change the answer.
    LinkOptions other = o;
    other.seed = 7;
    ASSERT_TRUE(quell::planner::plan_link(world, to, from, other));
    const auto second = quell::planner::plan_link(world, from, to, o);
    ASSERT_TRUE(second);
    EXPECT_EQ(quell::planner::polyline_vertices(first->path),
              quell::planner::polyline_vertices(second->path));
    EXPECT_EQ(first->iterations, second->iterations);
    expect_collision_free(fixtures, *first, from, to);
  }
}

TEST(PlanLink, DifferentSeedsSampleDifferently) {
  const CollisionWorld world(two_clamps(), kTool, kClearance);
  LinkOptions a, b;
  a.simplify_iterations = b.simplify_iterations = 0;  // the planner's raw paths
  a.seed = 1;
  b.seed = 2;
  const auto la = quell::planner::plan_link(world, Point(0.05, 0.1), Point(0.25, 0.1), a);
  const auto lb = quell::planner::plan_link(world, Point(0.05, 0.1), Point(0.25, 0.1), b);
  ASSERT_TRUE(la && lb);
  EXPECT_NE(quell::planner::polyline_vertices(la->path),
            quell::planner::polyline_vertices(lb->path));
}

TEST(PlanLink, SimplificationShortensTheRawPath) {
  const auto fixtures = two_clamps();
  const CollisionWorld world(fixtures, kTool, kClearance);
  LinkOptions raw;
  raw.simplify_iterations = 0;
  const Point from(0.05, 0.1), to(0.25, 0.1);
  const auto r = quell::planner::plan_link(world, from, to, raw);
  const auto s = quell::planner::plan_link(world, from, to, LinkOptions{});
  ASSERT_TRUE(r && s);
  EXPECT_LE(s->path.length_m(), r->path.length_m());
  expect_collision_free(fixtures, *s, from, to);
  // Every path from x = 0.05 to x = 0.25 crosses x = 0.15, which the clamps (grown by the check
  // radius rr) block for y in [-rr, 0.2 + rr]: by the triangle inequality it is at least
  // 2 hypot(0.1, 0.1 + rr) long. Going through the corners of the grown clamps' bounding box,
  // (0.1 - rr, 0.2 + rr) and (0.2 + rr, 0.2 + rr), is free and a little longer than the best.
  const double rr = kTool + kClearance;
  const double lower = 2 * std::hypot(0.1, 0.1 + rr);
  const double via_corners = 2 * std::hypot(0.05 - rr, 0.1 + rr) + 0.1 + 2 * rr;
  RecordProperty("simplified_length_m", std::to_string(s->path.length_m()));
  RecordProperty("raw_length_m", std::to_string(r->path.length_m()));
  EXPECT_LE(s->path.length_m(), 1.1 * via_corners);
  EXPECT_GE(s->path.length_m(), lower - 1e-9);
}

TEST(PlanLink, StraightLineWhenFree) {
  const CollisionWorld world(two_clamps(), kTool, kClearance);
  const auto l = quell::planner::plan_link(world, Point(0.05, 0.3), Point(0.25, 0.3));
  ASSERT_TRUE(l);
  EXPECT_EQ(l->method, "straight");
  EXPECT_EQ(l->path.segments().size(), 1u);
  EXPECT_EQ(l->iterations, 0u);
}

TEST(PlanLink, StartAndGoalValidation) {
  const CollisionWorld world(two_clamps(), kTool, kClearance);
  EXPECT_INVALID(quell::planner::plan_link(world, Point(0.12, 0.1), Point(0.25, 0.1)),
                 "planner::plan_link: from = (0.12, 0.1) m is not free: the tool (radius 0.005 m "
                 "+ clearance 5e-04 m) touches fixture 'clamp-left' (index 0)");
  // Outside the box but within the tool radius of it.
  EXPECT_INVALID(quell::planner::plan_link(world, Point(0.05, 0.1), Point(0.203, 0.1)),
                 "planner::plan_link: to = (0.203, 0.1) m is not free: the tool (radius 0.005 m "
                 "+ clearance 5e-04 m) touches fixture 'clamp-right' (index 1)");
  EXPECT_INVALID(quell::planner::plan_link(world, Point(0.05, 0.3), Point(0.05, 0.3)),
                 "planner::plan_link: from = to = (0.05, 0.3) m; a link needs two points");
  EXPECT_INVALID(quell::planner::plan_link(world, Point(NAN, 0.3), Point(0.05, 0.3)),
                 "planner::plan_link: from = (nan, 0.3) m and to = (0.05, 0.3) m must be finite");
  LinkOptions o;
  o.bounds = quell::geometry::BoundingBox{Point(0, 0), Point(0.3, 0.3)};
  EXPECT_INVALID(
      quell::planner::plan_link(world, Point(0.05, 0.1), Point(0.35, 0.1), o),
      "planner::plan_link: to = (0.35, 0.1) m must lie in bounds (0, 0) to (0.3, 0.3) m");
  o.bounds = quell::geometry::BoundingBox{Point(0, 0), Point(0, 0.3)};
  EXPECT_INVALID(quell::planner::plan_link(world, Point(0.05, 0.1), Point(0.25, 0.1), o),
                 "planner::plan_link: options.bounds = (0, 0) to (0, 0.3) m must be finite with "
                 "min < max on both axes");
  LinkOptions s;
  s.seed = 0;
  EXPECT_INVALID(quell::planner::plan_link(world, Point(0.05, 0.1), Point(0.25, 0.1), s),
                 "planner::plan_link: options.seed = 0 must be >= 1");
  LinkOptions it;
  it.max_iterations = 0;
  EXPECT_INVALID(quell::planner::plan_link(world, Point(0.05, 0.1), Point(0.25, 0.1), it),
                 "planner::plan_link: options.max_iterations = 0 must be >= 1");
  EXPECT_INVALID(quell::planner::parse_link_planner("prm"),
                 "planner::parse_link_planner: planner = 'prm' is not one of rrtconnect, bitstar");
}

TEST(PlanLink, WalledInGoalIsNoSolution) {
  // A closed frame of four boxes around (0.25, 0.25); the goal inside is free but unreachable.
  const std::vector<Fixture> frame = {
      quell::planner::box_fixture("south", Point(0.15, 0.15), Point(0.35, 0.17)),
      quell::planner::box_fixture("north", Point(0.15, 0.33), Point(0.35, 0.35)),
      quell::planner::box_fixture("west", Point(0.15, 0.15), Point(0.17, 0.35)),
      quell::planner::box_fixture("east", Point(0.33, 0.15), Point(0.35, 0.35))};
  const CollisionWorld world(frame, kTool, kClearance);
  for (const LinkPlanner planner : {LinkPlanner::kRrtConnect, LinkPlanner::kBitStar}) {
    LinkOptions o;
    o.planner = planner;
    o.max_iterations = 500;
    o.seed = 3;
    const auto l = quell::planner::plan_link(world, Point(0.05, 0.05), Point(0.25, 0.25), o);
    ASSERT_FALSE(l);
    EXPECT_THAT(l.error().reason,
                HasSubstr(std::string(quell::planner::link_planner_name(planner)) +
                          " found no collision-free link from (0.05, 0.05) to (0.25, 0.25) m "
                          "within 500 iterations (seed 3"));
  }
}

}  // namespace
