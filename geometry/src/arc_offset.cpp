// Arc-exact offsets from Clipper's topology (see arc_offset.hpp): no CGAL or Clipper here; the
// Clipper adapter gives the polyline, offset_polygon() (CGAL) is the fallback.
#include "arc_offset.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "checks.hpp"
#include "clipper_offset.hpp"
#include "quell/geometry/path_index.hpp"

namespace quell::geometry::detail {

namespace {

constexpr std::string_view kWhere = "geometry::arc_offset_polygon";
// Junctions nearer to each other than this are one point (the piece between them is dropped).
constexpr double kDegenerate_m = 1e-10;

double cross(const Point& a, const Point& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// A boundary feature: edge `index` (vertex index to vertex index + 1) or vertex `index` of a
// ring (0 the outer ring, then the holes).
struct Feature {
  std::size_t ring = 0, index = 0;
  bool vertex = false;
  bool operator==(const Feature&) const = default;
};

// A feature's offset curve: the line through p along unit u, or the circle about c.
struct Curve {
  bool circle = false;
  Point p = Point::Zero(), u = Point::Zero();
  Point c = Point::Zero();
};

// The polygon's rings, a nearest-point index per ring, and the offset curves of the features.
class Boundary {
 public:
  Boundary(const Polygon& polygon, double distance_m) : d_(distance_m), r_(std::abs(distance_m)) {
    rings_.push_back(&polygon.outer());
    for (const Ring& h : polygon.holes()) rings_.push_back(&h);
    for (Path& p : polygon.boundary_paths()) {
      boxes_.push_back(p.bounding_box());
      index_.emplace_back(std::move(p));
    }
  }

  [[nodiscard]] double radius() const { return r_; }
  [[nodiscard]] const Point& vertex(std::size_t ring, std::size_t i) const {
    return (*rings_[ring])[i];
  }
  [[nodiscard]] std::size_t next(std::size_t ring, std::size_t i) const {
    return (i + 1) % rings_[ring]->size();
  }
  // Unit direction of edge i.
  [[nodiscard]] Point unit(const Feature& e) const {
    return (vertex(e.ring, next(e.ring, e.index)) - vertex(e.ring, e.index)).normalized();
  }
  // Edge e's offset line is the edge moved by this vector (the region lies left of every edge:
  // an erosion moves it left, a growth right).
  [[nodiscard]] Point shift(const Feature& e) const {
    const Point u = unit(e);
    return -d_ * Point(-u.y(), u.x());
  }
  [[nodiscard]] Curve curve(const Feature& f) const {
    Curve c;
    c.circle = f.vertex;
    if (f.vertex) {
      c.c = vertex(f.ring, f.index);
    } else {
      c.p = vertex(f.ring, f.index) + shift(f);
      c.u = unit(f);
    }
    return c;
  }
  // Unit tangent of f's curve at q (up to sign).
  [[nodiscard]] Point tangent(const Feature& f, const Point& q) const {
    if (!f.vertex) return unit(f);
    const Point v = (q - vertex(f.ring, f.index)).normalized();
    return Point(-v.y(), v.x());
  }

  // The feature nearest to q and its distance, m: the edge if q's nearest boundary point is
  // inside it, else the vertex.
  [[nodiscard]] std::pair<Feature, double> nearest(const Point& q) const {
    double best = std::numeric_limits<double>::infinity();
    std::size_t ring = 0, edge = 0;
    for (std::size_t r = 0; r < index_.size(); ++r) {
      const Point lo = boxes_[r].min - q, hi = q - boxes_[r].max;
      if (lo.cwiseMax(hi).cwiseMax(Point::Zero()).norm() > best) continue;
      const PathProjection pr = index_[r].closest(q);
      if (pr.distance_m < best) {
        best = pr.distance_m;
        ring = r;
        edge = pr.segment;
      }
    }
    const Point& a = vertex(ring, edge);
    const Point& b = vertex(ring, next(ring, edge));
    const double t = (q - a).dot(b - a) / (b - a).squaredNorm();
    if (t <= 0.0) return {{ring, edge, true}, best};
    if (t >= 1.0) return {{ring, next(ring, edge), true}, best};
    return {{ring, edge, false}, best};
  }

 private:
  double d_, r_;
  std::vector<const Ring*> rings_;
  std::vector<PathIndex> index_;
  std::vector<BoundingBox> boxes_;
};

// The intersection of two offset curves nearest to `near` (a tangency within `slack_m` counts
// as one point), or nullopt.
std::optional<Point> intersect(const Curve& f, const Curve& g, double r, const Point& near,
                               double slack_m) {
  auto nearer = [&](const Point& a, const Point& b) {
    return (a - near).squaredNorm() <= (b - near).squaredNorm() ? a : b;
  };
  // Half chord length from h^2, a tangency within slack_m counting as h = 0.
  auto half = [&](double h2) -> std::optional<double> {
    if (h2 >= 0.0) return std::sqrt(h2);
    if (h2 >= -2.0 * r * slack_m) return 0.0;
    return std::nullopt;
  };
  if (!f.circle && !g.circle) {
    const double den = cross(f.u, g.u);
    if (den == 0.0) return std::nullopt;
    return Point(f.p + cross(g.p - f.p, g.u) / den * f.u);
  }
  if (f.circle != g.circle) {
    const Curve& line = f.circle ? g : f;
    const Curve& circle = f.circle ? f : g;
    const Point w = circle.c - line.p;
    const double t0 = w.dot(line.u);
    const auto h = half(r * r - (w - t0 * line.u).squaredNorm());
    if (!h) return std::nullopt;
    return nearer(line.p + (t0 - *h) * line.u, line.p + (t0 + *h) * line.u);
  }
  const Point dc = g.c - f.c;
  const double dist = dc.norm();
  if (dist == 0.0) return std::nullopt;
  const auto h = half(r * r - 0.25 * dist * dist);
  if (!h) return std::nullopt;
  const Point mid = f.c + 0.5 * dc, perp = Point(-dc.y(), dc.x()) / dist;
  return nearer(mid - *h * perp, mid + *h * perp);
}

// Signed area of a closed loop of lines and arcs, m^2.
double loop_area_m2(const std::vector<Segment>& segs) {
  double twice = 0.0;
  for (const Segment& s : segs) {
    if (s.is_arc()) {
      const Arc& a = s.as_arc();
      twice += a.radius_m * a.radius_m * a.sweep_rad + cross(a.center, s.end() - s.start());
    } else {
      twice += cross(s.start(), s.end());
    }
  }
  return 0.5 * twice;
}

// A run of Clipper's segments begin, begin + 1, ..., begin + count - 1 (mod m) from one
// feature; count 0 for a feature inserted between two runs.
struct Run {
  Feature f;
  std::size_t begin = 0, count = 0;
};

class Snapper {
 public:
  Snapper(const Polygon& polygon, double distance_m, double chord_tolerance_m,
          const ArcOffsetHooks& hooks)
      : b_(polygon, distance_m),
        d_(distance_m),
        r_(std::abs(distance_m)),
        tol_(chord_tolerance_m + 10.0 * kClipperUnit_m),
        hooks_(hooks) {}

  // The loop rebuilt exactly, or nullopt with the failed check in why_.
  std::optional<Path> loop(const ClipperLoop& cl, std::size_t which) {
    where_ = "loop " + std::to_string(which) + ": ";
    const std::vector<Point>& P = cl.points;
    const std::size_t m = P.size();
    if (m < 3) return fail("Clipper gave " + std::to_string(m) + " vertices");
    // 1. The feature of every Clipper segment, from its middle (a chord's middle is nearest to
    //    the vertex it goes round, a line's to its edge's interior: no tie at tangency points).
    std::vector<Feature> seg(m);
    for (std::size_t k = 0; k < m; ++k) {
      const auto [f, dist] = b_.nearest(0.5 * (P[k] + P[(k + 1) % m]));
      if (!(dist >= r_ - tol_ && dist <= r_ + 10.0 * kClipperUnit_m))
        return fail("segment " + std::to_string(k) + " lies " + format_number(dist) +
                    " m from the boundary, not |d| = " + format_number(r_) + " m");
      seg[k] = f;
    }
    // 2. Runs of one feature, starting at a change of feature.
    std::size_t k0 = m;
    for (std::size_t k = 0; k < m && k0 == m; ++k)
      if (!(seg[k] == seg[(k + m - 1) % m])) k0 = k;
    if (k0 == m) return fail("every segment comes from one feature");
    std::vector<Run> runs;
    for (std::size_t j = 0; j < m; ++j) {
      const std::size_t k = (k0 + j) % m;
      if (runs.empty() || !(runs.back().f == seg[k])) runs.push_back({seg[k], k, 0});
      ++runs.back().count;
    }
    // 3. Features Clipper left without a segment: the round join of a reflex corner too small
    //    for a chord, the offset of an edge shorter than Clipper's rounding.
    std::vector<Run> full;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      full.push_back(runs[i]);
      const Feature& f = runs[i].f;
      const Feature& g = runs[(i + 1) % runs.size()].f;
      const std::size_t at = (runs[i].begin + runs[i].count) % m;
      if (f.ring != g.ring || f.vertex != g.vertex || g.index != b_.next(f.ring, f.index)) continue;
      if (!f.vertex && cross(b_.unit(f), b_.unit(g)) * -d_ < 0.0)
        full.push_back({{f.ring, g.index, true}, at, 0});
      else if (f.vertex)
        full.push_back({{f.ring, f.index, false}, at, 0});
    }
    // 4. Junctions, each checked against Clipper's polyline near it.
    const std::size_t n = full.size();
    std::vector<Point> J(n);
    std::vector<double> slack(n);  // how far junction i may lie from Clipper's polyline
    for (std::size_t i = 0; i < n; ++i) {
      const Run& a = full[i];
      const Run& c = full[(i + 1) % n];
      const Point& near = P[(a.begin + a.count) % m];
      bool generic = false;
      const std::optional<Point> j = junction(a.f, c.f, near, generic);
      if (!j) return fail("no junction of runs " + std::to_string(i) + " and the next");
      J[i] = *j + hooks_.junction_shift_m;
      // Where two distant features cross at a small angle, the crossing of their chords moves
      // along them by up to the chord tolerance / sin(angle / 2).
      double allowed = tol_;
      if (generic)
        allowed /=
            std::max(0.01, 0.5 * std::abs(cross(b_.tangent(a.f, J[i]), b_.tangent(c.f, J[i]))));
      double dist = std::numeric_limits<double>::infinity();
      for (std::size_t k = a.begin, e = a.count + c.count + 1; e-- > 0; k = (k + 1) % m)
        dist = std::min(dist, Segment(Line{P[k], P[(k + 1) % m]}, kWhere).distance(J[i]));
      slack[i] = allowed;
      if (!(dist <= allowed))
        return fail("junction " + std::to_string(i) + " " + format_point(J[i]) + " m lies " +
                    format_number(dist) + " m from Clipper's polyline (allowed " +
                    format_number(allowed) + " m)");
    }
    // 5. Lines and arcs between the junctions, in the direction of the runs they replace.
    std::vector<Segment> segs;
    Point cur = J[n - 1];
    for (std::size_t i = 0; i < n; ++i) {
      const Run& run = full[i];
      const Point& end = J[i];
      const Point& first = P[run.begin];
      const Point& last = P[(run.begin + run.count) % m];
      if ((end - cur).norm() <= kDegenerate_m) {
        if ((last - first).norm() > 2.0 * tol_)
          return fail("run " + std::to_string(i) + " spans " +
                      format_number((last - first).norm()) + " m between coincident junctions");
        continue;
      }
      if (!run.f.vertex) {
        const Point u = b_.unit(run.f);
        if (!((end - cur).dot(u) > 0.0) || (last - first).dot(u) < -tol_)
          return fail("line " + std::to_string(i) + " runs against its edge");
        segs.emplace_back(Line{cur, end}, kWhere);
        cur = end;
        continue;
      }
      const Point c = b_.vertex(run.f.ring, run.f.index);
      const double sign = d_ < 0.0 ? -1.0 : 1.0;
      const double sweep =
          sign * sweep_to_rad(cur - c, end - c,
                              d_ < 0.0 ? Direction::kClockwise : Direction::kCounterClockwise);
      // Clipper's turn about c from cur through the run to end: each chord step turns the
      // arc's way, except near a junction, where Clipper's chords may cross as far off the
      // true point as the junction may lie off them (both ends of a step turning back lie that
      // near the junction); and the total is the arc's sweep (not a full turn more or less).
      const Point start = cur;
      const double near_start = slack[(i + n - 1) % n] + 2.0 * kClipperRounding_m;
      const double near_end = slack[i] + 2.0 * kClipperRounding_m;
      double turned = 0.0;
      Point from = cur;
      for (std::size_t k = run.begin, e = run.count + 2; e-- > 0; k = (k + 1) % m) {
        const Point& to = e == 0 ? end : P[k];
        const double step = std::atan2(cross(from - c, to - c), (from - c).dot(to - c));
        const bool by_junction =
            ((from - start).norm() <= near_start && (to - start).norm() <= near_start) ||
            ((from - end).norm() <= near_end && (to - end).norm() <= near_end);
        if (step * sign < 0.0 && !by_junction)
          return fail("arc " + std::to_string(i) + " turns against its Clipper run");
        turned += step;
        from = to;
      }
      if (!(std::abs(turned - sweep) <= 1e-6))
        return fail("arc " + std::to_string(i) + " sweeps " + format_number(sweep) +
                    " rad, Clipper's run " + format_number(turned) + " rad");
      const Point d0 = cur - c;
      segs.emplace_back(Arc{c, d0.norm(), std::atan2(d0.y(), d0.x()), sweep}, kWhere);
      cur = segs.back().end();
    }
    if (segs.size() < 2) return fail("fewer than two pieces");
    // 6. The loop has Clipper's orientation and, but for the chords, its area.
    double perimeter = 0.0;
    for (std::size_t k = 0; k < m; ++k) perimeter += (P[(k + 1) % m] - P[k]).norm();
    const double area = loop_area_m2(segs), clipper_area = signed_area_m2(P);
    if ((area < 0.0) != cl.is_hole || (clipper_area < 0.0) != cl.is_hole ||
        !(std::abs(area - clipper_area) <= 2.0 * tol_ * perimeter))
      return fail("area " + format_number(area) + " m^2, Clipper's " + format_number(clipper_area) +
                  " m^2");
    return Path::from_segments(std::move(segs));
  }

  [[nodiscard]] const std::string& why() const { return why_; }

 private:
  std::nullopt_t fail(const std::string& why) {
    why_ = where_ + why;
    return std::nullopt;
  }

  // The exact junction of f's curve followed by g's, near Clipper's transition point.
  std::optional<Point> junction(const Feature& f, const Feature& g, const Point& near,
                                bool& generic) const {
    const bool same_ring = f.ring == g.ring;
    // An edge and its end vertex: the tangency point at the edge's end.
    if (!f.vertex && g.vertex && same_ring && g.index == b_.next(f.ring, f.index))
      return Point(b_.vertex(g.ring, g.index) + b_.shift(f));
    // A vertex and the edge starting there: the tangency point at the edge's start.
    if (f.vertex && !g.vertex && same_ring && f.index == g.index)
      return Point(b_.vertex(f.ring, f.index) + b_.shift(g));
    // Consecutive edges on the side where their offset lines meet: v + a (s_f + s_g) with
    // (J - v) . s_f = r^2 (no cancellation at shallow corners).
    if (!f.vertex && !g.vertex && same_ring && g.index == b_.next(f.ring, f.index)) {
      const Point sf = b_.shift(f), sg = b_.shift(g);
      return Point(b_.vertex(g.ring, g.index) + r_ * r_ / (r_ * r_ + sf.dot(sg)) * (sf + sg));
    }
    generic = true;
    return intersect(b_.curve(f), b_.curve(g), r_, near, tol_);
  }

  Boundary b_;
  double d_, r_, tol_;
  ArcOffsetHooks hooks_;
  std::string where_, why_;
};

}  // namespace

std::optional<std::vector<OffsetLoop>> snapped_offset(const Polygon& polygon, double distance_m,
                                                      double chord_tolerance_m, std::string* reason,
                                                      const ArcOffsetHooks& hooks) {
  const std::vector<ClipperLoop> loops =
      clipper_offset_loops(polygon, distance_m, chord_tolerance_m);
  Snapper snap(polygon, distance_m, chord_tolerance_m, hooks);
  std::vector<OffsetLoop> out;
  out.reserve(loops.size());
  for (std::size_t i = 0; i < loops.size(); ++i) {
    std::optional<Path> p;
    try {
      p = snap.loop(loops[i], i);
    } catch (const std::invalid_argument& e) {
      // A piece the checks let through but Segment or Path rejects (e.g. a gap).
      if (reason) *reason = "loop " + std::to_string(i) + ": " + e.what();
      return std::nullopt;
    }
    if (!p) {
      if (reason) *reason = snap.why();
      return std::nullopt;
    }
    out.push_back({std::move(*p), loops[i].is_hole});
  }
  return out;
}

std::vector<OffsetLoop> arc_offset_polygon(const Polygon& polygon, double distance_m,
                                           double chord_tolerance_m, const OffsetOptions& cgal,
                                           ArcOffsetReport* report, const ArcOffsetHooks& hooks) {
  std::string why;
  std::optional<std::vector<OffsetLoop>> loops =
      snapped_offset(polygon, distance_m, chord_tolerance_m, &why, hooks);
  if (report) *report = {};
  if (loops) return std::move(*loops);
  if (report) {
    report->fell_back = true;
    report->reason = why;
  }
  return offset_polygon(polygon, distance_m, cgal);
}

}  // namespace quell::geometry::detail
