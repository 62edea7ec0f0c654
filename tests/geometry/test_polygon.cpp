// Polygons with holes: validation messages, and offsets checked independently of CGAL by
// sampling every offset loop and measuring its distance to the polygon's edges by brute force.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "../../geometry/src/arc_offset.hpp"
#include "quell/core/units.hpp"
#include "quell/geometry/polygon.hpp"
#include "quell_test/message.hpp"
#include "quell_test/seeded.hpp"

namespace quell::geometry {
namespace {

using quell_test::message_of;

Ring square_ring(double x0, double y0, double side, bool ccw = true) {
  Ring r{{x0, y0}, {x0 + side, y0}, {x0 + side, y0 + side}, {x0, y0 + side}};
  if (!ccw) std::reverse(r.begin(), r.end());
  return r;
}

// Largest |distance to the boundary - expected| over samples every `step` m along the loops.
double worst_distance_error(const Polygon& poly, const std::vector<OffsetLoop>& loops,
                            double expected_m, double step_m) {
  double worst = 0.0;
  for (const OffsetLoop& loop : loops) {
    const double len = loop.path.length_m();
    const auto n = static_cast<std::size_t>(std::ceil(len / step_m)) + 1;
    for (std::size_t k = 0; k < n; ++k) {
      const double s = std::min(len, static_cast<double>(k) * step_m);
      const double d = poly.boundary_distance_m(loop.path.point_at(s));
      worst = std::max(worst, std::abs(d - expected_m));
    }
  }
  return worst;
}

// A random star-shaped (hence simple) counter-clockwise ring around c.
Ring random_star(std::mt19937& rng, const Point& c, double r_lo, double r_hi, int n) {
  std::vector<double> angles;
  for (int i = 0; i < n; ++i) angles.push_back(quell_test::uniform(rng, 0.0, kTwoPi));
  std::sort(angles.begin(), angles.end());
  angles.erase(
      std::unique(angles.begin(), angles.end(), [](double a, double b) { return b - a < 1e-3; }),
      angles.end());
  Ring ring;
  for (double a : angles) {
    const double r = quell_test::uniform(rng, r_lo, r_hi);
    ring.emplace_back(c + r * Point(std::cos(a), std::sin(a)));
  }
  return ring;
}

// Case c of the seeded pocket cross-checks: a random star with 8 + c vertices, with a jittered
// heptagonal island (clockwise, simple by construction) for odd c.
Polygon random_pocket(std::mt19937& rng, int c) {
  const Point centre(0.05, 0.02);
  const Ring outer = random_star(rng, centre, 0.02, 0.05, 8 + c);
  std::vector<Ring> holes;
  if (c % 2 == 1) {
    Ring island;
    for (int i = 7; i-- > 0;) {
      const double a = kTwoPi * (i + quell_test::uniform(rng, 0.0, 0.6)) / 7.0;
      island.emplace_back(centre +
                          quell_test::uniform(rng, 0.004, 0.01) * Point(std::cos(a), std::sin(a)));
    }
    holes.push_back(island);
  }
  return Polygon::make(outer, holes);
}

TEST(Polygon, RejectsSelfIntersectionWithEdgeIndices) {
  const Ring bowtie{{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  const std::string m = message_of([&] { (void)Polygon::make(bowtie, {}, "job shape"); });
  EXPECT_NE(m.find("job shape: outer ring is self-intersecting: edge 0"), std::string::npos) << m;
  EXPECT_NE(m.find("rings must be simple"), std::string::npos) << m;
}

TEST(Polygon, RejectsWrongOrientationAndMisplacedHoles) {
  EXPECT_EQ(message_of([] { (void)Polygon::make(square_ring(0, 0, 1, false)); }),
            "geometry::Polygon::make: outer ring has signed area -1 m^2; it must be "
            "counter-clockwise (area > 0)");
  EXPECT_EQ(message_of([] {
              (void)Polygon::make(square_ring(0, 0, 1), {square_ring(0.25, 0.25, 0.5, true)});
            }),
            "geometry::Polygon::make: hole 0 has signed area 0.25 m^2; a hole must be clockwise "
            "(area < 0)");
  EXPECT_EQ(message_of(
                [] { (void)Polygon::make(square_ring(0, 0, 1), {square_ring(2, 2, 0.2, false)}); }),
            "geometry::Polygon::make: hole 0 vertex 0 (2, 2.2) m lies outside the outer ring; "
            "holes must be inside it");
  EXPECT_NE(message_of([] {
              (void)Polygon::make(square_ring(0, 0, 1), {square_ring(0.5, 0.5, 1, false)});
            }).find("rings must be disjoint"),
            std::string::npos);
  EXPECT_EQ(message_of([] {
              (void)Polygon::make({{0, 0}, {1, 0}});
            }),
            "geometry::Polygon::make: outer ring has 2 vertices; a ring needs at least 3");
  EXPECT_EQ(message_of([] {
              (void)Polygon::make({{0, 0}, {1, 0}, {1, 0}, {0, 1}});
            }),
            "geometry::Polygon::make: outer ring vertices 1 and 2 coincide at (1, 0) m; "
            "consecutive vertices must differ");
}

TEST(Polygon, AreaWithHole) {
  const Polygon p = Polygon::make(square_ring(0, 0, 1), {square_ring(0.25, 0.25, 0.5, false)});
  EXPECT_DOUBLE_EQ(p.area_m2(), 0.75);
}

// Golden: a square of side a grown by r is four sides and four quarter circles, length
// 4 a + 2 pi r, with exactly four arcs of radius r.
TEST(Offset, GrownSquareHasArcCornersOfTheToolRadius) {
  const double a = 0.1, r = 0.003;
  const Polygon p = Polygon::make(square_ring(0, 0, a));
  const auto loops = contour_toolpath(p, r, ContourSide::kOutside);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_FALSE(loops[0].is_hole);
  EXPECT_NEAR(loops[0].path.length_m(), 4 * a + kTwoPi * r, 1e-6);
  int arcs = 0;
  for (const Segment& s : loops[0].path.segments()) {
    if (!s.is_arc()) continue;
    ++arcs;
    EXPECT_NEAR(s.as_arc().radius_m, r, 1e-6);
  }
  EXPECT_EQ(arcs, 4);
  EXPECT_TRUE(loops[0].path.is_closed());
  EXPECT_LT(worst_distance_error(p, loops, r, 1e-4), 1e-6);
}

// Smallest and largest (distance to the boundary - expected) over samples every `step` m along
// the loops and at every segment's end and middle (a chord's middle is its farthest point from
// the arc it replaces).
struct ErrorRange {
  double lo = 0.0, hi = 0.0;
};
ErrorRange distance_error_range(const Polygon& poly, const std::vector<OffsetLoop>& loops,
                                double expected_m, double step_m) {
  ErrorRange e{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  auto add = [&](const Point& q) {
    const double d = poly.boundary_distance_m(q) - expected_m;
    e.lo = std::min(e.lo, d);
    e.hi = std::max(e.hi, d);
  };
  for (const OffsetLoop& loop : loops) {
    const double len = loop.path.length_m();
    const auto n = static_cast<std::size_t>(std::ceil(len / step_m)) + 1;
    for (std::size_t k = 0; k < n; ++k)
      add(loop.path.point_at(std::min(len, static_cast<double>(k) * step_m)));
    for (const Segment& s : loop.path.segments()) {
      add(s.start());
      add(s.point_at(0.5 * s.length_m()));
    }
  }
  return e;
}

bool has_arc(const std::vector<OffsetLoop>& loops) {
  for (const OffsetLoop& l : loops)
    for (const Segment& s : l.path.segments())
      if (s.is_arc()) return true;
  return false;
}

// An L-shaped pocket with a square island: every ring point lies at its ring's distance from
// the walls and the island (the concave corner and the island become arcs). Arc rings (CGAL)
// within 1 um either side (its approximation bound is 0.1 um); polyline rings (Clipper) at
// most chord_tolerance_m nearer to the walls (chords cut inside the round corners) and at most
// Clipper's 4 nm rounding farther.
TEST(Offset, PocketRingsKeepTheirDistanceFromWallsAndIsland) {
  const Ring l_shape{{0, 0}, {0.1, 0}, {0.1, 0.04}, {0.04, 0.04}, {0.04, 0.1}, {0, 0.1}};
  const Polygon p = Polygon::make(l_shape, {square_ring(0.012, 0.012, 0.012, false)});
  for (const PocketRings method :
       {PocketRings::kArcFinishPolylineInner, PocketRings::kCgalFinishPolylineInner,
        PocketRings::kAllArcs, PocketRings::kAllPolylines}) {
    for (const double chord_tol : {1e-6, 1e-5}) {
      SCOPED_TRACE("method " + std::to_string(static_cast<int>(method)) + " chord tolerance " +
                   std::to_string(chord_tol));
      PocketOptions opt;
      opt.tool_radius_m = 0.002;
      opt.stepover_m = 0.0015;
      opt.rings = method;
      opt.chord_tolerance_m = chord_tol;
      const auto rings = pocket_toolpath(p, opt);
      ASSERT_GE(rings.size(), 3u);
      double worst_chord = 0.0;
      for (std::size_t k = 0; k < rings.size(); ++k) {
        SCOPED_TRACE("ring " + std::to_string(k));
        const bool arcs = method == PocketRings::kAllArcs ||
                          (k == 0 && (method == PocketRings::kArcFinishPolylineInner ||
                                      method == PocketRings::kCgalFinishPolylineInner));
        // Arc rings have round corners while they pass a concave corner or the island (the
        // innermost ones, past both, are straight).
        if (arcs && k == 0) {
          EXPECT_TRUE(has_arc(rings[k]));
        }
        if (!arcs) {
          EXPECT_FALSE(has_arc(rings[k]));
        }
        const ErrorRange e =
            distance_error_range(p, rings[k], 0.002 + static_cast<double>(k) * 0.0015, 5e-5);
        if (arcs) {
          EXPECT_GT(e.lo, -1e-6);
          EXPECT_LT(e.hi, 1e-6);
        } else {
          EXPECT_GE(e.lo, -chord_tol);
          EXPECT_LE(e.hi, 4e-9);
          worst_chord = std::min(worst_chord, e.lo);
        }
      }
      // The bound is not loose: the worst chord uses at least a fifth of it.
      if (method != PocketRings::kAllArcs) {
        EXPECT_LT(worst_chord, -0.2 * chord_tol);
      }
      // Ring 0 runs along the walls (one outer loop) and around the island (one hole loop).
      ASSERT_EQ(rings[0].size(), 2u);
      EXPECT_EQ(std::count_if(rings[0].begin(), rings[0].end(), [](auto& l) { return l.is_hole; }),
                1);
      // The pocket is used up: the next ring would be empty.
      EXPECT_TRUE(offset_polygon(p, -(0.002 + static_cast<double>(rings.size()) * 0.0015)).empty());
    }
  }
}

// Cross-check of the two offset implementations: Clipper's polyline rings have the same loops
// as CGAL's arc rings (same count, same holes, lengths within 0.1 mm) on seeded random star
// polygons, with and without an island, at distances that split some of them into several
// loops. Length: a chord is shorter than its arc by far less than 1 um, but chords lie up to
// chord_tolerance_m outside the true region, and where two round corners cross at a sharp
// angle a (a near pinch) the crossing moves by up to chord_tolerance_m / sin(a / 2) along it
// (10 um seen at a = 0.12 rad).
TEST(Offset, PolylineRingsHaveTheLoopsOfTheArcRings) {
  constexpr std::uint32_t kSeed = 20261215;
  int split = 0, with_hole_loops = 0;
  for (int c = 0; c < 16; ++c) {
    SCOPED_TRACE(quell_test::trace("polyline vs arc rings", kSeed, c));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(c));
    const Polygon p = random_pocket(rng, c);
    PocketOptions opt;
    opt.tool_radius_m = quell_test::uniform(rng, 0.001, 0.003);
    opt.stepover_m = quell_test::uniform(rng, 0.001, 2 * opt.tool_radius_m);
    opt.rings = PocketRings::kAllArcs;
    const auto arc_rings = pocket_toolpath(p, opt);
    opt.rings = PocketRings::kAllPolylines;
    const auto poly_rings = pocket_toolpath(p, opt);
    ASSERT_EQ(poly_rings.size(), arc_rings.size());
    for (std::size_t k = 0; k < arc_rings.size(); ++k) {
      SCOPED_TRACE("ring " + std::to_string(k));
      auto summary = [](const std::vector<OffsetLoop>& loops) {
        std::vector<std::pair<bool, double>> v;
        for (const OffsetLoop& l : loops) v.emplace_back(l.is_hole, l.path.length_m());
        std::sort(v.begin(), v.end());
        return v;
      };
      const auto a = summary(arc_rings[k]), b = summary(poly_rings[k]);
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].first, b[i].first);
        EXPECT_NEAR(a[i].second, b[i].second, 1e-4);
      }
      split += arc_rings[k].size() - std::count_if(arc_rings[k].begin(), arc_rings[k].end(),
                                                   [](auto& l) { return l.is_hole; }) >
               1;
      with_hole_loops += a.front().first || a.back().first;
      const ErrorRange e = distance_error_range(
          p, poly_rings[k], opt.tool_radius_m + static_cast<double>(k) * opt.stepover_m, 2e-4);
      EXPECT_GE(e.lo, -opt.chord_tolerance_m);
      EXPECT_LE(e.hi, 4e-9);
    }
  }
  // The cases bite: some rings split into several regions, some go around the island.
  EXPECT_GT(split, 0);
  EXPECT_GT(with_hole_loops, 0);
}

TEST(Offset, SeededStarPolygonsBothSides) {
  constexpr std::uint32_t kSeed = 20261214;
  for (int c = 0; c < 12; ++c) {
    SCOPED_TRACE(quell_test::trace("star offset", kSeed, c));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(c));
    const Polygon p = Polygon::make(random_star(rng, Point(0.05, 0.02), 0.02, 0.05, 9));
    const double r = quell_test::uniform(rng, 0.001, 0.004);
    for (const ContourSide side : {ContourSide::kOutside, ContourSide::kInside}) {
      const auto loops = contour_toolpath(p, r, side);
      ASSERT_FALSE(loops.empty());
      EXPECT_LT(worst_distance_error(p, loops, r, 2e-4), 1e-6);
    }
  }
}

TEST(Offset, RejectsBadOptions) {
  const Polygon p = Polygon::make(square_ring(0, 0, 1));
  EXPECT_EQ(message_of([&] { (void)offset_polygon(p, 0.0); }),
            "geometry::offset_polygon: distance_m = 0 m must be != 0");
  PocketOptions opt;
  opt.tool_radius_m = 0.01;
  opt.stepover_m = 0.03;
  EXPECT_EQ(message_of([&] { (void)pocket_toolpath(p, opt); }),
            "geometry::pocket_toolpath: stepover_m = 0.03 m must be <= 2 tool_radius_m = 0.02 m "
            "(wider steps leave material between rings)");
  opt.stepover_m = 0.01;
  opt.chord_tolerance_m = 1e-8;
  EXPECT_EQ(message_of([&] { (void)pocket_toolpath(p, opt); }),
            "geometry::pocket_toolpath: options.chord_tolerance_m = 1e-08 m must be >= 4e-08 m "
            "(ten times Clipper's rounding)");
  opt.rings = PocketRings::kAllArcs;  // no polyline ring: the chord tolerance is not used
  EXPECT_FALSE(pocket_toolpath(p, opt).empty());
}

}  // namespace
}  // namespace quell::geometry

namespace quell::geometry {
namespace {

// Raster of a square pocket with a square island: every scan line ends at the tool radius
// from the walls or the island, lies inside the eroded region, and lines are <= pitch apart.
TEST(Raster, ScanLinesEndAtTheToolRadiusAndStayInside) {
  const Ring outer{{0, 0}, {0.1, 0}, {0.1, 0.06}, {0, 0.06}};
  const Ring island{{0.04, 0.02}, {0.04, 0.04}, {0.06, 0.04}, {0.06, 0.02}};
  const Polygon p = Polygon::make(outer, {island});
  for (const double angle : {0.0, 0.3, kPi / 2}) {
    SCOPED_TRACE("angle " + std::to_string(angle));
    RasterOptions o;
    o.tool_radius_m = 0.003;
    o.pitch_m = 0.002;
    o.angle_rad = angle;
    const std::vector<Path> lines = raster_toolpath(p, o);
    ASSERT_GT(lines.size(), 20u);
    for (const Path& l : lines) {
      EXPECT_NEAR(p.boundary_distance_m(l.start()), 0.003, 1e-6);
      EXPECT_NEAR(p.boundary_distance_m(l.end()), 0.003, 1e-6);
      for (int k = 1; k < 10; ++k) {
        const Point q = l.point_at(l.length_m() * k / 10.0);
        EXPECT_GE(p.boundary_distance_m(q), 0.003 - 1e-6);
        EXPECT_TRUE(ring_contains(outer, q) && !ring_contains(island, q));
      }
    }
    // Scan lines are at most one pitch apart (offsets along the normal).
    const Point v(-std::sin(angle), std::cos(angle));
    std::vector<double> w;
    for (const Path& l : lines) w.push_back(v.dot(l.start()));
    std::sort(w.begin(), w.end());
    for (std::size_t i = 1; i < w.size(); ++i)
      EXPECT_LE(w[i] - w[i - 1], 0.002 + 2e-8);  // + the vertex nudge
  }
}

}  // namespace
}  // namespace quell::geometry

// Arc-exact rings from Clipper's topology (geometry/src/arc_offset.cpp), checked against CGAL
// (an independent implementation), against the polygon's own distance (exactness), a golden
// case written out by hand, and the fallback to CGAL.
namespace quell::geometry {
namespace {

// One expected segment: a line, or an arc about `center` sweeping `sweep` rad.
struct Piece {
  bool arc = false;
  Point start, end;
  Point center = Point::Zero();
  double radius = 0.0, sweep = 0.0;
};

Piece piece_of(const Segment& s) {
  Piece p{s.is_arc(), s.start(), s.end()};
  if (s.is_arc()) {
    p.center = s.as_arc().center;
    p.radius = s.as_arc().radius_m;
    p.sweep = s.as_arc().sweep_rad;
  }
  return p;
}

std::vector<Piece> pieces_of(const Path& p) {
  std::vector<Piece> out;
  for (const Segment& s : p.segments()) out.push_back(piece_of(s));
  return out;
}

// The index of the segment of `path` starting within tol of p, or size() if none.
std::size_t segment_starting_at(const Path& path, const Point& p, double tol) {
  for (std::size_t i = 0; i < path.segments().size(); ++i)
    if ((path.segments()[i].start() - p).norm() <= tol) return i;
  return path.segments().size();
}

// `got` has the pieces of `want` in the same order after aligning the first one: same kinds,
// ends within tol, arcs with the same centre and radius within tol and sweeps within tol of
// arc length.
void expect_same_pieces(const std::vector<Piece>& got, const std::vector<Piece>& want, double tol) {
  ASSERT_EQ(got.size(), want.size());
  const std::size_t n = want.size();
  std::size_t k0 = 0;
  while (k0 < n && (got[k0].start - want.front().start).norm() > tol) ++k0;
  ASSERT_LT(k0, n) << "no segment starts at the expected first point";
  for (std::size_t i = 0; i < n; ++i) {
    SCOPED_TRACE("segment " + std::to_string(i));
    const Piece& g = got[(k0 + i) % n];
    const Piece& w = want[i];
    ASSERT_EQ(g.arc, w.arc);
    EXPECT_LE((g.start - w.start).norm(), tol);
    EXPECT_LE((g.end - w.end).norm(), tol);
    if (w.arc) {
      EXPECT_LE((g.center - w.center).norm(), tol);
      EXPECT_NEAR(g.radius, w.radius, tol);
      EXPECT_NEAR(g.sweep * w.radius, w.sweep * w.radius, tol);  // arc length
    }
  }
}

void expect_same_loop(const Path& got, const std::vector<Piece>& want, double tol) {
  ASSERT_EQ(got.segments().size(), want.size());
  expect_same_pieces(pieces_of(got), want, tol);
}

// CGAL's pieces of a loop follow ours: aligned at our first segment's start, each of our
// segments is covered by one or more consecutive CGAL pieces of the same kind (CGAL splits the
// offset of one edge into several lines through rational points near it), every piece's ends
// within tol of our segment, arcs with our centre and radius within tol, the last piece ending
// within tol of our segment's end; every CGAL piece is used once. CGAL pieces shorter than tol
// (the lines of a few nm it puts between arcs whose approximated ends miss) only need to lie
// within tol of our segment.
void expect_follows(const Path& ours, const Path& cgal, double tol) {
  const std::vector<Segment>& theirs = cgal.segments();
  const std::size_t n = theirs.size();
  const std::size_t k0 = segment_starting_at(cgal, ours.start(), tol);
  ASSERT_LT(k0, n) << "no CGAL piece starts at our first point";
  std::size_t used = 0;
  for (std::size_t i = 0; i < ours.segments().size(); ++i) {
    SCOPED_TRACE("segment " + std::to_string(i));
    const Segment& w = ours.segments()[i];
    bool done = false;
    while (!done) {
      ASSERT_LT(used, n) << "CGAL's pieces end before ours";
      const Segment& g = theirs[(k0 + used++) % n];
      // CGAL's approximated arc ends do not always meet: it joins them by a line of a few nm.
      if (g.length_m() <= tol) {
        EXPECT_LE(w.distance(g.start()), tol);
        done = (g.end() - w.end()).norm() <= tol;
        continue;
      }
      ASSERT_EQ(g.is_arc(), w.is_arc());
      EXPECT_LE(w.distance(g.start()), tol);
      EXPECT_LE(w.distance(g.end()), tol);
      if (w.is_arc()) {
        EXPECT_LE((g.as_arc().center - w.as_arc().center).norm(), tol);
        EXPECT_NEAR(g.as_arc().radius_m, w.as_arc().radius_m, tol);
        EXPECT_GT(g.as_arc().sweep_rad * w.as_arc().sweep_rad, 0.0);
      }
      done = (g.end() - w.end()).norm() <= tol;
    }
  }
  EXPECT_EQ(used, n);
}

// Ours has no two consecutive segments on one curve (lines on one line, arcs on one circle).
void expect_minimal(const Path& p) {
  const std::vector<Segment>& segs = p.segments();
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const Segment& a = segs[i];
    const Segment& b = segs[(i + 1) % segs.size()];
    if (a.is_arc() != b.is_arc()) continue;
    if (a.is_arc()) {
      EXPECT_GT((a.as_arc().center - b.as_arc().center).norm(), 1e-12) << "arcs " << i;
    } else {
      const Point u = a.end_tangent(), v = b.start_tangent();
      EXPECT_GT(std::abs(u.x() * v.y() - u.y() * v.x()), 0.0) << "lines " << i;
    }
  }
}

// Same loops as CGAL's (matched by kind and by a shared segment start; CGAL orders its loops
// differently), each followed by CGAL's pieces as expect_follows.
void expect_same_as_cgal(const std::vector<OffsetLoop>& got, const std::vector<OffsetLoop>& cgal,
                         double tol) {
  ASSERT_EQ(got.size(), cgal.size());
  std::vector<bool> used(cgal.size(), false);
  for (std::size_t i = 0; i < got.size(); ++i) {
    SCOPED_TRACE("loop " + std::to_string(i));
    std::size_t match = cgal.size();
    for (std::size_t j = 0; j < cgal.size() && match == cgal.size(); ++j)
      if (!used[j] && cgal[j].is_hole == got[i].is_hole &&
          segment_starting_at(cgal[j].path, got[i].path.start(), tol) <
              cgal[j].path.segments().size())
        match = j;
    ASSERT_LT(match, cgal.size()) << "no CGAL loop passes through this loop's start";
    used[match] = true;
    expect_minimal(got[i].path);
    expect_follows(got[i].path, cgal[match].path, tol);
  }
}

// Largest |distance to the boundary - expected| over 16 samples per segment (ends included).
double worst_exact_error(const Polygon& poly, const std::vector<OffsetLoop>& loops, double r) {
  double worst = 0.0;
  for (const OffsetLoop& l : loops)
    for (const Segment& s : l.path.segments())
      for (int k = 0; k <= 16; ++k)
        worst = std::max(
            worst, std::abs(poly.boundary_distance_m(s.point_at(s.length_m() * k / 16.0)) - r));
  return worst;
}

std::vector<OffsetLoop> snapped(const Polygon& p, double d, double chord_tol = 1e-6) {
  std::string why;
  auto loops = detail::snapped_offset(p, d, chord_tol, &why);
  EXPECT_TRUE(loops.has_value()) << why;
  return loops ? *loops : std::vector<OffsetLoop>{};
}

// Golden: an L-shaped pocket (reflex corner at (40, 40) mm) with a 12 mm square island, tool
// radius 2 mm. The outer loop: the walls moved in by 2 mm, one quarter arc about the reflex
// corner; the island's loop (clockwise): its sides moved out by 2 mm, quarter arcs about its
// corners. All to 1e-12 m: the geometry is exact.
TEST(ArcOffset, GoldenLPocketWithSquareIsland) {
  const Ring l_shape{{0, 0}, {0.1, 0}, {0.1, 0.04}, {0.04, 0.04}, {0.04, 0.1}, {0, 0.1}};
  const Polygon p = Polygon::make(l_shape, {square_ring(0.012, 0.012, 0.012, false)});
  const double r = 0.002, q = kPi / 2;
  const auto loops = snapped(p, -r);
  ASSERT_EQ(loops.size(), 2u);
  EXPECT_FALSE(loops[0].is_hole);
  EXPECT_TRUE(loops[1].is_hole);
  auto line = [](Point a, Point b) { return Piece{false, a, b}; };
  auto arc = [&](Point a, Point b, Point c, double sweep) {
    return Piece{true, a, b, c, r, sweep};
  };
  expect_same_loop(
      loops[0].path,
      {line({0.002, 0.002}, {0.098, 0.002}), line({0.098, 0.002}, {0.098, 0.038}),
       line({0.098, 0.038}, {0.04, 0.038}), arc({0.04, 0.038}, {0.038, 0.04}, {0.04, 0.04}, -q),
       line({0.038, 0.04}, {0.038, 0.098}), line({0.038, 0.098}, {0.002, 0.098}),
       line({0.002, 0.098}, {0.002, 0.002})},
      1e-12);
  expect_same_loop(loops[1].path,
                   {line({0.012, 0.026}, {0.024, 0.026}),
                    arc({0.024, 0.026}, {0.026, 0.024}, {0.024, 0.024}, -q),
                    line({0.026, 0.024}, {0.026, 0.012}),
                    arc({0.026, 0.012}, {0.024, 0.010}, {0.024, 0.012}, -q),
                    line({0.024, 0.010}, {0.012, 0.010}),
                    arc({0.012, 0.010}, {0.010, 0.012}, {0.012, 0.012}, -q),
                    line({0.010, 0.012}, {0.010, 0.024}),
                    arc({0.010, 0.024}, {0.012, 0.026}, {0.012, 0.024}, -q)},
                   1e-12);
  EXPECT_LT(worst_exact_error(p, loops, r), 1e-12);
}

// Cross-check with CGAL and exactness on seeded random star polygons, half with an island, at
// every pocket ring's distance (some split into several loops, some go round the island) and
// grown: the same loops, segments and kinds within 1e-6 m (CGAL's tolerance is 1e-7 m), and
// every sample of every segment exactly |d| from the boundary (1e-9 m: no approximation).
TEST(ArcOffset, SameLoopsAsCgalAndExactOnRandomPolygons) {
  constexpr std::uint32_t kSeed = 20261215;  // PolylineRingsHaveTheLoopsOfTheArcRings' polygons
  int compared = 0, split = 0, round_island = 0, fell_back = 0;
  for (int c = 0; c < 16; ++c) {
    SCOPED_TRACE(quell_test::trace("arc-exact vs CGAL", kSeed, c));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(c));
    const Polygon p = random_pocket(rng, c);
    const double r0 = quell_test::uniform(rng, 0.001, 0.003);
    const double step = quell_test::uniform(rng, 0.001, 2 * r0);
    std::vector<double> distances{quell_test::uniform(rng, 0.001, 0.004)};
    for (double d = r0; !offset_polygon(p, -d).empty(); d += step) distances.push_back(-d);
    for (const double d : distances) {
      SCOPED_TRACE("d = " + std::to_string(d));
      detail::ArcOffsetReport report;
      const auto loops = detail::arc_offset_polygon(p, d, 1e-6, {}, &report);
      if (report.fell_back) {
        ++fell_back;
        ADD_FAILURE() << "fell back: " << report.reason;
        continue;
      }
      const auto cgal = offset_polygon(p, d);
      expect_same_as_cgal(loops, cgal, 1e-6);
      EXPECT_LT(worst_exact_error(p, loops, std::abs(d)), 1e-9);
      ++compared;
      split += std::count_if(loops.begin(), loops.end(), [](auto& l) { return !l.is_hole; }) > 1;
      round_island += std::any_of(loops.begin(), loops.end(), [](auto& l) { return l.is_hole; });
    }
  }
  EXPECT_GE(compared, 100);
  // The cases bite: some rings split at bottlenecks, some go round the island.
  EXPECT_GT(split, 0);
  EXPECT_GT(round_island, 0);
  EXPECT_EQ(fell_back, 0);
}

// Erosions down to where the region vanishes, at chord tolerances 40 nm to 10 um: arcs of far
// apart vertices cross at small angles and Clipper's chords cross off the true point (its
// chords there may turn back near the junction). The seeds are those where a 300-case stress
// run (2972 rings, with islands in every third case; here none) fell back to CGAL under an
// earlier, stricter arc check. The same loops as CGAL's, exact, no fallback.
TEST(ArcOffset, DeepErosionsMatchCgal) {
  int compared = 0;
  for (const int c : {64, 78, 97, 105, 108, 112, 116, 117, 139}) {
    SCOPED_TRACE(quell_test::trace("deep erosion", 1000, c));
    std::mt19937 rng(1000 + static_cast<std::uint32_t>(c));
    std::vector<double> angles;
    for (int i = 0; i < 5 + c % 40; ++i) angles.push_back(quell_test::uniform(rng, 0.0, kTwoPi));
    std::sort(angles.begin(), angles.end());
    angles.erase(
        std::unique(angles.begin(), angles.end(), [](double a, double b) { return b - a < 1e-3; }),
        angles.end());
    Ring outer;
    for (const double a : angles)
      outer.emplace_back(Point(0.05, 0.02) +
                         quell_test::uniform(rng, 0.02, 0.05) * Point(std::cos(a), std::sin(a)));
    const Polygon p = Polygon::make(outer);
    const double tol = std::array<double, 4>{1e-5, 1e-6, 1e-7, 4e-8}[c % 4];
    for (double d = -quell_test::uniform(rng, 0.0005, 0.003);;
         d -= quell_test::uniform(rng, 0.0005, 0.004)) {
      SCOPED_TRACE("d = " + std::to_string(d));
      const auto cgal = offset_polygon(p, d);
      if (cgal.empty()) break;
      detail::ArcOffsetReport report;
      const auto loops = detail::arc_offset_polygon(p, d, tol, {}, &report);
      ASSERT_FALSE(report.fell_back) << report.reason;
      expect_same_as_cgal(loops, cgal, 1e-6);
      EXPECT_LT(worst_exact_error(p, loops, std::abs(d)), 1e-9);
      ++compared;
    }
  }
  EXPECT_GT(compared, 40);
}

// The benchmark's 500-vertex polygon (bench/bench_planner.cpp): ring 0 of its pocket.
TEST(ArcOffset, SameLoopsAsCgalOnTheBenchmarkPolygon) {
  Ring ring;
  for (int i = 0; i < 500; ++i) {
    const double a = kTwoPi * i / 500.0;
    const double rho = 0.1 + 0.01 * std::sin(7 * a) + 0.004 * std::cos(23 * a);
    ring.emplace_back(rho * std::cos(a), rho * std::sin(a));
  }
  const Polygon p = Polygon::make(ring);
  const auto loops = snapped(p, -0.003);
  expect_same_as_cgal(loops, offset_polygon(p, -0.003), 1e-6);
  EXPECT_LT(worst_exact_error(p, loops, 0.003), 1e-9);
  EXPECT_TRUE(has_arc(loops));
}

// A junction moved by 10 um (a test hook) fails the checks against Clipper's polyline: the
// ring is CGAL's, segment for segment, and the report says so.
TEST(ArcOffset, FallsBackToCgalWhenACheckFails) {
  const Ring l_shape{{0, 0}, {0.1, 0}, {0.1, 0.04}, {0.04, 0.04}, {0.04, 0.1}, {0, 0.1}};
  const Polygon p = Polygon::make(l_shape, {square_ring(0.012, 0.012, 0.012, false)});
  detail::ArcOffsetReport report;
  detail::ArcOffsetHooks hooks;
  hooks.junction_shift_m = Point(1e-5, 0.0);
  const auto loops = detail::arc_offset_polygon(p, -0.002, 1e-6, {}, &report, hooks);
  EXPECT_TRUE(report.fell_back);
  EXPECT_NE(report.reason.find("from Clipper's polyline"), std::string::npos) << report.reason;
  const auto cgal = offset_polygon(p, -0.002);
  ASSERT_EQ(loops.size(), cgal.size());
  for (std::size_t i = 0; i < loops.size(); ++i) {
    ASSERT_EQ(loops[i].path.segments().size(), cgal[i].path.segments().size());
    for (std::size_t k = 0; k < loops[i].path.segments().size(); ++k) {
      EXPECT_EQ(loops[i].path.segments()[k].start(), cgal[i].path.segments()[k].start());
      EXPECT_EQ(loops[i].path.segments()[k].is_arc(), cgal[i].path.segments()[k].is_arc());
    }
  }
  // Without the hook the same call does not fall back.
  (void)detail::arc_offset_polygon(p, -0.002, 1e-6, {}, &report);
  EXPECT_FALSE(report.fell_back) << report.reason;
}

}  // namespace
}  // namespace quell::geometry
