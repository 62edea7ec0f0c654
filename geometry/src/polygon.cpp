// Polygon validation and queries (no CGAL here: the offsets live in cgal_offset.cpp).
#include "quell/geometry/polygon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "arc_offset.hpp"
#include "checks.hpp"
#include "clipper_offset.hpp"

namespace quell::geometry {

namespace {

double cross(const Point& a, const Point& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Orientation of c relative to the line a->b: +1 left, -1 right, 0 on it.
int orient(const Point& a, const Point& b, const Point& c) {
  const double v = cross(b - a, c - a);
  return v > 0.0 ? 1 : (v < 0.0 ? -1 : 0);
}

bool on_segment(const Point& a, const Point& b, const Point& p) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= p.y() && p.y() <= std::max(a.y(), b.y());
}

// Closed segments [a, b] and [c, d] share a point.
bool segments_touch(const Point& a, const Point& b, const Point& c, const Point& d) {
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 != o2 && o3 != o4 && o1 * o2 <= 0 && o3 * o4 <= 0) {
    if (o1 != 0 || o2 != 0) return true;
  }
  if (o1 == 0 && on_segment(a, b, c)) return true;
  if (o2 == 0 && on_segment(a, b, d)) return true;
  if (o3 == 0 && on_segment(c, d, a)) return true;
  if (o4 == 0 && on_segment(c, d, b)) return true;
  return false;
}

std::string ring_name(std::size_t r) {
  return r == 0 ? std::string("outer ring") : "hole " + std::to_string(r - 1);
}

struct Edge {
  std::size_t ring, index;
  Point a, b;
};

}  // namespace

double signed_area_m2(const Ring& ring) {
  double twice = 0.0;
  for (std::size_t i = 0; i < ring.size(); ++i)
    twice += cross(ring[i], ring[(i + 1) % ring.size()]);
  return 0.5 * twice;
}

bool ring_contains(const Ring& ring, const Point& p) {
  bool inside = false;
  const std::size_t n = ring.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Point& a = ring[i];
    const Point& b = ring[j];
    if (on_segment(a, b, p) && orient(a, b, p) == 0) return false;
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

Polygon Polygon::make(Ring outer, std::vector<Ring> holes, std::string_view name) {
  std::vector<const Ring*> rings{&outer};
  for (const Ring& h : holes) rings.push_back(&h);
  std::vector<Edge> edges;
  for (std::size_t r = 0; r < rings.size(); ++r) {
    const Ring& ring = *rings[r];
    if (ring.size() < 3)
      fail_input(name, ring_name(r) + " has " + std::to_string(ring.size()) +
                           " vertices; a ring needs at least 3");
    for (std::size_t i = 0; i < ring.size(); ++i) {
      detail::require_finite_point(name, ring_name(r) + " vertex " + std::to_string(i), ring[i]);
      const Point& next = ring[(i + 1) % ring.size()];
      if (ring[i] == next)
        fail_input(name, ring_name(r) + " vertices " + std::to_string(i) + " and " +
                             std::to_string((i + 1) % ring.size()) + " coincide at " +
                             detail::format_point(next) + " m; consecutive vertices must differ");
      edges.push_back({r, i, ring[i], next});
    }
  }
  // Every pair of edges: only neighbours in the same ring may touch, at their shared vertex.
  for (std::size_t e = 0; e < edges.size(); ++e) {
    for (std::size_t f = e + 1; f < edges.size(); ++f) {
      const Edge& p = edges[e];
      const Edge& q = edges[f];
      const BoundingBox bp{p.a.cwiseMin(p.b), p.a.cwiseMax(p.b)};
      const BoundingBox bq{q.a.cwiseMin(q.b), q.a.cwiseMax(q.b)};
      if ((bp.max.array() < bq.min.array()).any() || (bq.max.array() < bp.min.array()).any())
        continue;
      if (p.ring == q.ring) {
        const std::size_t n = rings[p.ring]->size();
        const bool adjacent = (p.index + 1) % n == q.index || (q.index + 1) % n == p.index;
        if (adjacent) {
          // Neighbours share one vertex; they must not overlap beyond it (a spike back).
          const Point shared = (p.index + 1) % n == q.index ? p.b : p.a;
          const Point u = (p.index + 1) % n == q.index ? Point(p.a - shared) : Point(p.b - shared);
          const Point v = (p.index + 1) % n == q.index ? Point(q.b - shared) : Point(q.a - shared);
          if (cross(u, v) == 0.0 && u.dot(v) > 0.0)
            fail_input(name, ring_name(p.ring) + " edges " + std::to_string(p.index) + " and " +
                                 std::to_string(q.index) + " fold back onto each other at " +
                                 detail::format_point(shared) + " m; rings must be simple");
          continue;
        }
      }
      if (segments_touch(p.a, p.b, q.a, q.b)) {
        if (p.ring == q.ring)
          fail_input(name, ring_name(p.ring) + " is self-intersecting: edge " +
                               std::to_string(p.index) + " " + detail::format_point(p.a) + "-" +
                               detail::format_point(p.b) + " m touches edge " +
                               std::to_string(q.index) + " " + detail::format_point(q.a) + "-" +
                               detail::format_point(q.b) + " m; rings must be simple");
        fail_input(name, ring_name(p.ring) + " edge " + std::to_string(p.index) + " touches " +
                             ring_name(q.ring) + " edge " + std::to_string(q.index) + " near " +
                             detail::format_point(q.a) + " m; rings must be disjoint");
      }
    }
  }
  for (std::size_t r = 0; r < rings.size(); ++r) {
    const double area = signed_area_m2(*rings[r]);
    if (r == 0 && !(area > 0.0))
      fail_input(name, "outer ring has signed area " + format_number(area) +
                           " m^2; it must be counter-clockwise (area > 0)");
    if (r > 0 && !(area < 0.0))
      fail_input(name, ring_name(r) + " has signed area " + format_number(area) +
                           " m^2; a hole must be clockwise (area < 0)");
  }
  for (std::size_t h = 0; h < holes.size(); ++h) {
    if (!ring_contains(outer, holes[h].front()))
      fail_input(name, ring_name(h + 1) + " vertex 0 " + detail::format_point(holes[h].front()) +
                           " m lies outside the outer ring; holes must be inside it");
    for (std::size_t g = 0; g < holes.size(); ++g) {
      if (g != h && ring_contains(holes[g], holes[h].front()))
        fail_input(name, ring_name(h + 1) + " lies inside " + ring_name(g + 1) +
                             "; holes must not be nested");
    }
  }
  return Polygon(std::move(outer), std::move(holes));
}

double Polygon::area_m2() const {
  double a = signed_area_m2(outer_);
  for (const Ring& h : holes_) a += signed_area_m2(h);
  return a;
}

std::vector<Path> Polygon::boundary_paths() const {
  std::vector<Path> out;
  auto add = [&](const Ring& ring) {
    PathBuilder b(ring.front());
    for (std::size_t i = 1; i < ring.size(); ++i) b.line_to(ring[i]);
    b.line_to(ring.front());
    out.push_back(b.build());
  };
  add(outer_);
  for (const Ring& h : holes_) add(h);
  return out;
}

double Polygon::boundary_distance_m(const Point& p) const {
  double best = std::numeric_limits<double>::infinity();
  auto scan = [&](const Ring& ring) {
    for (std::size_t i = 0; i < ring.size(); ++i) {
      const Point& a = ring[i];
      const Point& b = ring[(i + 1) % ring.size()];
      const Point d = b - a;
      const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
      best = std::min(best, (p - (a + t * d)).norm());
    }
  };
  scan(outer_);
  for (const Ring& h : holes_) scan(h);
  return best;
}

std::vector<OffsetLoop> contour_toolpath(const Polygon& polygon, double tool_radius_m,
                                         ContourSide side, const OffsetOptions& options) {
  require_positive("geometry::contour_toolpath", "tool_radius_m", tool_radius_m, "m");
  return offset_polygon(polygon, side == ContourSide::kOutside ? tool_radius_m : -tool_radius_m,
                        options);
}

std::vector<std::vector<OffsetLoop>> pocket_toolpath(const Polygon& polygon,
                                                     const PocketOptions& options) {
  constexpr std::string_view kWhere = "geometry::pocket_toolpath";
  require_positive(kWhere, "tool_radius_m", options.tool_radius_m, "m");
  require_positive(kWhere, "stepover_m", options.stepover_m, "m");
  if (!(options.stepover_m <= 2.0 * options.tool_radius_m))
    fail_input(kWhere,
               "stepover_m = " + format_number(options.stepover_m) +
                   " m must be <= 2 tool_radius_m = " + format_number(2.0 * options.tool_radius_m) +
                   " m (wider steps leave material between rings)");
  require_count_at_least(kWhere, "max_rings", options.max_rings, 1);
  if (options.rings != PocketRings::kAllArcs)
    detail::require_chord_tolerance(kWhere, "options.chord_tolerance_m", options.chord_tolerance_m);
  std::vector<std::vector<OffsetLoop>> rings;
  for (std::size_t k = 0; k < options.max_rings; ++k) {
    const double d = options.tool_radius_m + static_cast<double>(k) * options.stepover_m;
    std::vector<OffsetLoop> ring;
    if (options.rings == PocketRings::kAllArcs ||
        (k == 0 && options.rings == PocketRings::kCgalFinishPolylineInner))
      ring = offset_polygon(polygon, -d, options.offset);
    else if (k == 0 && options.rings == PocketRings::kArcFinishPolylineInner)
      ring = detail::arc_offset_polygon(polygon, -d, options.chord_tolerance_m, options.offset);
    else
      ring = detail::clipper_offset_polygon(polygon, -d, options.chord_tolerance_m);
    if (ring.empty()) break;
    rings.push_back(std::move(ring));
  }
  return rings;
}

std::vector<Path> raster_toolpath(const Polygon& polygon, const RasterOptions& options) {
  constexpr std::string_view kWhere = "geometry::raster_toolpath";
  require_positive(kWhere, "tool_radius_m", options.tool_radius_m, "m");
  require_positive(kWhere, "pitch_m", options.pitch_m, "m");
  require_finite(kWhere, "angle_rad", options.angle_rad, "rad");
  const std::vector<OffsetLoop> loops =
      offset_polygon(polygon, -options.tool_radius_m, options.offset);
  if (loops.empty()) return {};
  const Point u(std::cos(options.angle_rad), std::sin(options.angle_rad));
  const Point v(-u.y(), u.x());
  double w0 = std::numeric_limits<double>::infinity(), w1 = -w0, scale = 0.0;
  for (const OffsetLoop& l : loops) {
    const BoundingBox& b = l.path.bounding_box();
    for (const Point& c :
         {b.min, b.max, Point(b.min.x(), b.max.y()), Point(b.max.x(), b.min.y())}) {
      w0 = std::min(w0, v.dot(c));
      w1 = std::max(w1, v.dot(c));
      scale = std::max(scale, c.norm());
    }
  }
  // The box bounds the region's extent along v; the true extremes come from the segments.
  double e0 = std::numeric_limits<double>::infinity(), e1 = -e0;
  for (const OffsetLoop& l : loops) {
    for (const Segment& s : l.path.segments()) {
      if (s.is_arc()) {
        const Arc& a = s.as_arc();
        for (const double sgn : {-1.0, 1.0}) {
          const Point p = a.center + sgn * a.radius_m * v;
          if (s.closest(p).distance_m <= 1e-12 * (1.0 + scale)) {
            e0 = std::min(e0, v.dot(p));
            e1 = std::max(e1, v.dot(p));
          }
        }
      }
      for (const Point& p : {s.start(), s.end()}) {
        e0 = std::min(e0, v.dot(p));
        e1 = std::max(e1, v.dot(p));
      }
    }
  }
  w0 = e0;
  w1 = e1;
  const double nudge = 1e-9 * (1.0 + scale);
  const double span = std::max(0.0, w1 - w0 - 2.0 * nudge);
  const double count = std::ceil(span / options.pitch_m) + 1.0;
  if (!(count <= static_cast<double>(kMaxRasterLines)))
    fail_input(kWhere, "the scan would have " + format_number(count) + " lines; at most " +
                           std::to_string(kMaxRasterLines) + " (raise pitch_m)");
  const auto n = static_cast<std::size_t>(count);
  std::vector<Path> out;
  std::vector<double> hits;
  for (std::size_t k = 0; k < n; ++k) {
    double c = w0 + nudge +
               (n == 1 ? 0.5 * span : span * static_cast<double>(k) / static_cast<double>(n - 1));
    // Keep the scan off vertices so every crossing is counted once.
    for (int tries = 0; tries < 8; ++tries) {
      bool at_vertex = false;
      for (const OffsetLoop& l : loops)
        for (const Segment& s : l.path.segments())
          if (std::abs(v.dot(s.start()) - c) <= nudge) at_vertex = true;
      if (!at_vertex) break;
      c += 2.0 * nudge;
    }
    hits.clear();
    for (const OffsetLoop& l : loops) {
      for (const Segment& s : l.path.segments()) {
        if (!s.is_arc()) {
          const double wa = v.dot(s.start()) - c, wb = v.dot(s.end()) - c;
          if ((wa < 0.0) != (wb < 0.0)) {
            const double t = wa / (wa - wb);
            hits.push_back(u.dot(s.start() + t * (s.end() - s.start())));
          }
          continue;
        }
        const Arc& a = s.as_arc();
        const double dw = c - v.dot(a.center);
        if (std::abs(dw) >= a.radius_m) continue;
        const double h = std::sqrt(a.radius_m * a.radius_m - dw * dw);
        for (const double sgn : {-1.0, 1.0}) {
          const Point p = a.center + dw * v + sgn * h * u;
          if (s.closest(p).distance_m <= 1e-9 * (1.0 + a.radius_m)) {
            // On the sweep (not merely near an end point beyond it).
            const SegmentProjection pr = s.closest(p);
            if (pr.s_m > 0.0 && pr.s_m < s.length_m()) hits.push_back(u.dot(p));
          }
        }
      }
    }
    std::sort(hits.begin(), hits.end());
    std::vector<Path> line_cuts;
    for (std::size_t i = 0; i + 1 < hits.size(); i += 2) {
      if (!(hits[i + 1] - hits[i] > 1e-9 * (1.0 + scale))) continue;
      line_cuts.push_back(
          PathBuilder(hits[i] * u + c * v).line_to(hits[i + 1] * u + c * v).build());
    }
    if (k % 2 == 1) {
      std::reverse(line_cuts.begin(), line_cuts.end());
      for (Path& p : line_cuts) p = PathBuilder(p.end()).line_to(p.start()).build();
    }
    for (Path& p : line_cuts) out.push_back(std::move(p));
  }
  return out;
}

}  // namespace quell::geometry
