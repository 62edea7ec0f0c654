// Toolpaths joined by planned links (planner::link_rapids): cutting moves kept exactly and
// checked against the fixtures (arcs through chords of bounded sagitta), blocked rapids replaced
// by links that an independent exact footprint distance (no FCL) finds clear, reproducibility,
// dwells kept in place, and the errors and "no solution" cases.

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "quell/planner/link_rapids.hpp"
#include "quell_test/footprint.hpp"
#include "quell_test/message.hpp"
#include "quell_test/seeded.hpp"

namespace {

using quell::geometry::Arc;
using quell::geometry::Line;
using quell::geometry::Path;
using quell::geometry::Point;
using quell::geometry::Segment;
using quell::planner::BlockedRapids;
using quell::planner::box_fixture;
using quell::planner::CollisionWorld;
using quell::planner::Fixture;
using quell::planner::link_rapids;
using quell::planner::MoveKind;
using quell::planner::Toolpath;
using quell_test::footprint_distance;
using quell_test::oracle_distance;
using quell_test::uniform;
using ::testing::HasSubstr;

constexpr double kTool = 0.003;      // m, tool radius
constexpr double kClearance = 5e-4;  // m
constexpr double kFclTolerance = 1e-6;

// A closed square cut of side 2h around c: four lines, counter-clockwise from the lower left.
Path square_cut(const Point& c, double h) {
  const Point p0 = c + Point(-h, -h), p1 = c + Point(h, -h), p2 = c + Point(h, h),
              p3 = c + Point(-h, h);
  return Path::from_segments(
      {Segment(Line{p0, p1}), Segment(Line{p1, p2}), Segment(Line{p2, p3}), Segment(Line{p3, p0})});
}

// A full-circle cut of radius r around c, starting at angle 0.
Path circle_cut(const Point& c, double r) {
  return Path::from_segments({Segment(Arc{c, r, 0.0, 2 * M_PI})});
}

TEST(LinkRapids, BlockedRapidsBecomeClearLinksAndCutsStayExact) {
  // Seeded tables: 6-12 box clamps in [0, 0.4]^2, 4-6 cuts (squares and circles) placed where
  // the independent oracle finds them clear by tool radius + clearance + 1 mm, joined by rapids.
  constexpr std::uint32_t kSeed = 7300;
  int planned = 0, straight = 0;
  for (int c = 0; c < 24; ++c) {
    SCOPED_TRACE(quell_test::trace("link_rapids", kSeed, c));
    std::mt19937 rng(kSeed + c);
    std::vector<Fixture> fixtures;
    const int n_fix = 6 + static_cast<int>(rng() % 7);
    for (int i = 0; i < n_fix; ++i) {
      const Point m(uniform(rng, 0.04, 0.36), uniform(rng, 0.04, 0.36));
      const Point h(uniform(rng, 0.004, 0.03), uniform(rng, 0.004, 0.03));
      fixtures.push_back(box_fixture("clamp" + std::to_string(i), m - h, m + h));
    }
    const double need = kTool + kClearance + 1e-3;
    auto free_point = [&](double extra) {
      for (;;) {
        const Point p(uniform(rng, 0.0, 0.4), uniform(rng, 0.0, 0.4));
        if (oracle_distance(fixtures, p, p) > need + extra) return p;
      }
    };
    Toolpath tp(free_point(0.0));
    const int n_cuts = 4 + static_cast<int>(rng() % 3);
    for (int k = 0; k < n_cuts; ++k) {
      const double size = uniform(rng, 0.003, 0.01);
      const Point centre = free_point(size * std::sqrt(2.0));
      const Path cut = k % 2 == 0 ? square_cut(centre, size) : circle_cut(centre, size);
      tp.rapid_to(cut.start());
      tp.cut(cut, 0.05);
      if (k == 1) tp.dwell(0.25);
    }
    tp.rapid_to(free_point(0.0));

    const CollisionWorld world(fixtures, kTool, kClearance);
    quell::planner::LinkOptions opt;
    opt.seed = 11;
    const auto linked = link_rapids(tp, world, opt);
    ASSERT_TRUE(linked) << linked.error().reason;
    planned += static_cast<int>(linked->rapids_planned);
    straight += static_cast<int>(linked->rapids_straight);
    EXPECT_EQ(linked->rapids_planned + linked->rapids_straight,
              static_cast<std::size_t>(n_cuts + 1));

    // The cuts, in order, are the input's cuts exactly; every rapid line is clear by the oracle;
    // the path is continuous; dwells sit before the same cut.
    std::vector<const quell::planner::ToolpathMove*> cuts_in, cuts_out;
    for (const auto& m : tp.moves())
      if (m.kind == MoveKind::kFeed) cuts_in.push_back(&m);
    Point at = linked->toolpath.start();
    EXPECT_EQ((at - tp.start()).norm(), 0.0);
    for (const auto& m : linked->toolpath.moves()) {
      EXPECT_LE((m.segment.start() - at).norm(), 1e-12);
      at = m.segment.end();
      if (m.kind == MoveKind::kFeed) {
        cuts_out.push_back(&m);
        continue;
      }
      const double d = oracle_distance(fixtures, m.segment.start(), m.segment.end());
      EXPECT_GE(d, kTool + kClearance - kFclTolerance)
          << "rapid from (" << m.segment.start().transpose() << ") to ("
          << m.segment.end().transpose() << ")";
    }
    EXPECT_LE((at - tp.current()).norm(), 1e-12);
    ASSERT_EQ(cuts_out.size(), cuts_in.size());
    for (std::size_t k = 0; k < cuts_in.size(); ++k) {
      EXPECT_EQ(cuts_out[k]->segment.start(), cuts_in[k]->segment.start());
      EXPECT_EQ(cuts_out[k]->segment.end(), cuts_in[k]->segment.end());
      EXPECT_EQ(cuts_out[k]->segment.is_arc(), cuts_in[k]->segment.is_arc());
      EXPECT_EQ(cuts_out[k]->feed_m_s, cuts_in[k]->feed_m_s);
    }
    ASSERT_EQ(linked->toolpath.dwells().size(), 1u);
    const std::size_t before = linked->toolpath.dwells()[0].before_move;
    ASSERT_LT(before, linked->toolpath.moves().size());
    // The dwell follows the second cut (the move before it is that cut's last segment).
    ASSERT_GT(before, 0u);
    const auto& prev = linked->toolpath.moves()[before - 1];
    EXPECT_EQ(prev.kind, MoveKind::kFeed);
    EXPECT_EQ(prev.segment.end(), tp.moves()[tp.dwells()[0].before_move - 1].segment.end());

    // Same seed, same toolpath.
    const auto again = link_rapids(tp, world, opt);
    ASSERT_TRUE(again);
    ASSERT_EQ(again->toolpath.moves().size(), linked->toolpath.moves().size());
    for (std::size_t k = 0; k < again->toolpath.moves().size(); ++k)
      EXPECT_EQ(again->toolpath.moves()[k].segment.end(),
                linked->toolpath.moves()[k].segment.end());
  }
  // Both kinds occur on these tables (so neither branch is vacuous).
  EXPECT_GT(planned, 10);
  EXPECT_GT(straight, 10);
}

TEST(LinkRapids, ACuttingArcThatBulgesIntoAFixtureIsFoundThroughItsChords) {
  // A half circle of radius 20 mm from (0, 0) to (0.04, 0) bulging up to y = 20 mm; a box whose
  // lower face is at y = 20 mm + tool radius + g. Its chord (the straight line) is 20 mm away.
  const Arc half{Point(0.02, 0.0), 0.02, M_PI, -M_PI};  // clockwise over the top
  for (const double g : {-0.2e-3, 0.3e-3 + kClearance}) {
    const double face = 0.02 + kTool + g;
    const Fixture box = box_fixture("lid", Point(0.0, face), Point(0.04, face + 0.01));
    const CollisionWorld world({box}, kTool, kClearance);
    Toolpath tp(Point(0.0, 0.0));
    tp.feed(Segment(half), 0.05, 7);
    const double exact = footprint_distance(Point(0.02, 0.02), Point(0.02, 0.02), box);
    if (g < 0) {
      ASSERT_LT(exact, kTool);  // the tool really cuts into it at the top of the arc
      const std::string msg = quell_test::message_of([&] { (void)link_rapids(tp, world); });
      EXPECT_THAT(msg, HasSubstr("planner::link_rapids"));
      EXPECT_THAT(msg, HasSubstr("G-code line 7"));
      EXPECT_THAT(msg, HasSubstr("fixture 'lid'"));
    } else {
      // Clear by tool radius + clearance + 0.3 mm at the top: passes.
      EXPECT_TRUE(link_rapids(tp, world));
    }
  }
}

TEST(LinkRapids, StraightOnlyRejectsABlockedRapidAndNamesTheFixture) {
  const Fixture wall = box_fixture("wall", Point(0.05, -0.1), Point(0.06, 0.1));
  const CollisionWorld world({wall}, kTool, kClearance);
  Toolpath tp(Point(0.0, 0.0));
  tp.rapid_to(Point(0.12, 0.0));
  tp.feed(Segment(Line{Point(0.12, 0.0), Point(0.13, 0.0)}), 0.05);
  const auto rejected = link_rapids(tp, world, {}, BlockedRapids::kReject);
  ASSERT_FALSE(rejected);
  EXPECT_THAT(rejected.error().reason, HasSubstr("move 0"));
  EXPECT_THAT(rejected.error().reason, HasSubstr("fixture 'wall'"));
  // Planned: around the wall's end (it is 0.2 m long), every line clear by the oracle.
  const auto planned = link_rapids(tp, world);
  ASSERT_TRUE(planned) << planned.error().reason;
  EXPECT_EQ(planned->rapids_planned, 1u);
  for (const auto& m : planned->toolpath.moves()) {
    if (m.kind == MoveKind::kRapid) {
      EXPECT_GE(footprint_distance(m.segment.start(), m.segment.end(), wall),
                kTool + kClearance - kFclTolerance);
    }
  }
}

TEST(LinkRapids, WalledInTargetIsNoSolutionAndATargetInsideAFixtureIsBadInput) {
  // A ring of four boxes around (0.1, 0.1) with no gap the tool fits through.
  const std::vector<Fixture> walls = {box_fixture("s", Point(0.05, 0.05), Point(0.15, 0.06)),
                                      box_fixture("n", Point(0.05, 0.14), Point(0.15, 0.15)),
                                      box_fixture("w", Point(0.05, 0.05), Point(0.06, 0.15)),
                                      box_fixture("e", Point(0.14, 0.05), Point(0.15, 0.15))};
  const CollisionWorld world(walls, kTool, kClearance);
  Toolpath tp(Point(0.0, 0.0));
  tp.rapid_to(Point(0.1, 0.1));
  tp.feed(Segment(Line{Point(0.1, 0.1), Point(0.11, 0.1)}), 0.05);
  quell::planner::LinkOptions opt;
  opt.max_iterations = 2000;
  const auto none = link_rapids(tp, world, opt);
  ASSERT_FALSE(none);
  EXPECT_THAT(none.error().reason, HasSubstr("rapid move 0"));

  Toolpath into(Point(0.0, 0.0));
  into.rapid_to(Point(0.1, 0.055));  // inside box "s"
  into.feed(Segment(Line{Point(0.1, 0.055), Point(0.11, 0.055)}), 0.05);
  EXPECT_THROW((void)link_rapids(into, world, opt), std::invalid_argument);
}

}  // namespace
