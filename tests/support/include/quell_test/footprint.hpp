#pragma once
// Exact 2-D distances from the tool centre's path to fixture footprints, written independently of
// the planner's FCL checker: the test oracle for collision-freedom of planned links.
//
// A fixture's footprint is its vertical projection: a box's rectangle, or the union of a mesh's
// triangles projected onto the table. The tool moving straight from a to b is free of a fixture
// exactly when this distance exceeds the tool radius. Point-to-segment distances reuse
// geometry::Segment::closest; everything else is orientation tests.

#include <algorithm>
#include <array>
#include <limits>
#include <variant>
#include <vector>

#include "quell/geometry/segment.hpp"
#include "quell/planner/fixtures.hpp"

namespace quell_test {

using quell::geometry::Point;

inline double cross2(const Point& u, const Point& v) {
  return u.x() * v.y() - u.y() * v.x();
}

// Distance from p to the closed segment [a, b] (a == b allowed).
inline double point_segment_distance(const Point& p, const Point& a, const Point& b) {
  if (a == b) return (p - a).norm();
  return quell::geometry::Segment(quell::geometry::Line{a, b}).closest(p).distance_m;
}

// Distance between closed segments [a, b] and [c, d]: 0 if they cross, else the smallest
// end-point-to-segment distance (touching and collinear cases give 0 that way).
inline double segment_segment_distance(const Point& a, const Point& b, const Point& c,
                                       const Point& d) {
  const double d1 = cross2(b - a, c - a), d2 = cross2(b - a, d - a);
  const double d3 = cross2(d - c, a - c), d4 = cross2(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return 0.0;
  return std::min({point_segment_distance(a, c, d), point_segment_distance(b, c, d),
                   point_segment_distance(c, a, b), point_segment_distance(d, a, b)});
}

// p in the closed triangle (either winding); a triangle of zero area contains nothing (its
// edges still count through segment distances).
inline bool in_triangle(const Point& p, const Point& t0, const Point& t1, const Point& t2) {
  if (cross2(t1 - t0, t2 - t0) == 0.0) return false;
  const double s0 = cross2(t1 - t0, p - t0), s1 = cross2(t2 - t1, p - t1),
               s2 = cross2(t0 - t2, p - t2);
  const bool neg = s0 < 0 || s1 < 0 || s2<0, pos = s0> 0 || s1 > 0 || s2 > 0;
  return !(neg && pos);
}

// Distance from segment [a, b] to the filled triangle t.
inline double segment_triangle_distance(const Point& a, const Point& b,
                                        const std::array<Point, 3>& t) {
  if (in_triangle(a, t[0], t[1], t[2]) || in_triangle(b, t[0], t[1], t[2])) return 0.0;
  return std::min({segment_segment_distance(a, b, t[0], t[1]),
                   segment_segment_distance(a, b, t[1], t[2]),
                   segment_segment_distance(a, b, t[2], t[0])});
}

// Distance from the segment [a, b] (a == b: a point) to the fixture's footprint, m.
inline double footprint_distance(const Point& a, const Point& b, const quell::planner::Fixture& f) {
  if (const auto* box = std::get_if<quell::planner::BoxFootprint>(&f.shape)) {
    const Point p0 = box->min, p1(box->max.x(), box->min.y()), p2 = box->max,
                p3(box->min.x(), box->max.y());
    return std::min(segment_triangle_distance(a, b, {p0, p1, p2}),
                    segment_triangle_distance(a, b, {p0, p2, p3}));
  }
  const auto& mesh = std::get<quell::planner::TriangleMesh>(f.shape);
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : mesh.triangles) {
    best = std::min(best, segment_triangle_distance(
                              a, b,
                              {mesh.vertices[t[0]].head<2>(), mesh.vertices[t[1]].head<2>(),
                               mesh.vertices[t[2]].head<2>()}));
    if (best == 0.0) break;
  }
  return best;
}

// Smallest footprint_distance from the segment [a, b] to any of the fixtures, m.
inline double oracle_distance(const std::vector<quell::planner::Fixture>& fixtures, const Point& a,
                              const Point& b) {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& f : fixtures) d = std::min(d, footprint_distance(a, b, f));
  return d;
}

}  // namespace quell_test
