// The Clipper adapter (libpolyclipping): round-joined polygon offsets as polylines. The only
// translation unit of the geometry module that includes Clipper.
#include "clipper_offset.hpp"

#include <clipper.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "checks.hpp"

namespace quell::geometry::detail {

namespace {

constexpr std::string_view kWhere = "geometry::clipper_offset_polygon";

ClipperLib::Path to_clipper(const Ring& ring) {
  // Clipper's fast (64-bit) arithmetic holds coordinates up to loRange; beyond it switches to
  // 128-bit products by itself, up to hiRange.
  constexpr double kLimit = static_cast<double>(ClipperLib::hiRange) / 4.0;
  ClipperLib::Path out;
  out.reserve(ring.size());
  for (const Point& v : ring) {
    const Point u = v / kClipperUnit_m;
    if (!(std::abs(u.x()) < kLimit && std::abs(u.y()) < kLimit))
      fail_input(kWhere, "vertex " + format_point(v) + " m lies beyond Clipper's range of " +
                             format_number(kLimit * kClipperUnit_m) + " m");
    out.emplace_back(static_cast<ClipperLib::cInt>(std::llround(u.x())),
                     static_cast<ClipperLib::cInt>(std::llround(u.y())));
  }
  return out;
}

// Clipper's vertices in metres, duplicates dropped, oriented counter-clockwise (outer) or
// clockwise (hole).
ClipperLoop to_loop(const ClipperLib::Path& contour, bool hole) {
  ClipperLoop loop{{}, hole};
  std::vector<Point>& pts = loop.points;
  pts.reserve(contour.size());
  for (const ClipperLib::IntPoint& q : contour) {
    const Point p(static_cast<double>(q.X) * kClipperUnit_m,
                  static_cast<double>(q.Y) * kClipperUnit_m);
    if (pts.empty() || p != pts.back()) pts.push_back(p);
  }
  while (pts.size() > 1 && pts.back() == pts.front()) pts.pop_back();
  if ((signed_area_m2(pts) < 0.0) != hole) std::reverse(pts.begin(), pts.end());
  return loop;
}

// Outer boundaries, each followed by its holes, then the regions inside those holes.
void collect(const ClipperLib::PolyNode& outer, std::vector<ClipperLoop>& out) {
  if (outer.Contour.size() < 3) return;
  out.push_back(to_loop(outer.Contour, false));
  for (const ClipperLib::PolyNode* h : outer.Childs)
    if (h->Contour.size() >= 3) out.push_back(to_loop(h->Contour, true));
  for (const ClipperLib::PolyNode* h : outer.Childs)
    for (const ClipperLib::PolyNode* inner : h->Childs) collect(*inner, out);
}

}  // namespace

void require_chord_tolerance(std::string_view where, std::string_view name, double value) {
  require_finite(where, name, value, "m");
  if (!(value >= 10.0 * kClipperRounding_m))
    fail_input(where, std::string(name) + " = " + format_number(value) +
                          " m must be >= " + format_number(10.0 * kClipperRounding_m) +
                          " m (ten times Clipper's rounding)");
}

std::vector<ClipperLoop> clipper_offset_loops(const Polygon& polygon, double distance_m,
                                              double chord_tolerance_m) {
  require_chord_tolerance(kWhere, "chord_tolerance_m", chord_tolerance_m);
  ClipperLib::Paths rings;
  rings.push_back(to_clipper(polygon.outer()));
  for (const Ring& h : polygon.holes()) rings.push_back(to_clipper(h));
  // Clipper places the chord ends on the arc; the step count per corner is rounded, so a chord
  // may span up to 1.5 nominal steps and its sagitta reach 1.5^2 = 2.25 times ArcTolerance.
  ClipperLib::ClipperOffset offset;
  offset.ArcTolerance = (chord_tolerance_m - kClipperRounding_m) / 2.25 / kClipperUnit_m;
  offset.AddPaths(rings, ClipperLib::jtRound, ClipperLib::etClosedPolygon);
  ClipperLib::PolyTree tree;
  offset.Execute(tree, distance_m / kClipperUnit_m);
  std::vector<ClipperLoop> out;
  for (const ClipperLib::PolyNode* outer : tree.Childs) collect(*outer, out);
  return out;
}

std::vector<OffsetLoop> clipper_offset_polygon(const Polygon& polygon, double distance_m,
                                               double chord_tolerance_m) {
  std::vector<OffsetLoop> out;
  for (const ClipperLoop& loop : clipper_offset_loops(polygon, distance_m, chord_tolerance_m)) {
    const std::vector<Point>& pts = loop.points;
    std::vector<Segment> segs;
    segs.reserve(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i)
      segs.emplace_back(Line{pts[i], pts[(i + 1) % pts.size()]}, kWhere);
    out.push_back({Path::from_segments(std::move(segs)), loop.is_hole});
  }
  return out;
}

}  // namespace quell::geometry::detail
