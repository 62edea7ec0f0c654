#pragma once
/// Polygons with holes and their offsets (SI units: m). Offsets are computed by CGAL behind an
/// adapter (geometry/src/cgal_offset.cpp); this header exposes Eigen and std only.

#include <cstddef>
#include <string_view>
#include <vector>

#include "quell/geometry/path.hpp"
#include "quell/geometry/shapes.hpp"

namespace quell::geometry {

/// A closed ring of vertices (m), the closing edge from back() to front() implied.
using Ring = std::vector<Point>;

/// Signed area of a ring, m^2 (> 0 counter-clockwise). Never throws.
double signed_area_m2(const Ring& ring);

/// True if p lies strictly inside the ring (even-odd rule; points on an edge count as
/// outside). Never throws.
bool ring_contains(const Ring& ring, const Point& p);

/// A validated polygon with holes: the outer ring counter-clockwise, every hole clockwise,
/// each ring simple (no two edges touch except neighbours at their shared vertex), rings
/// pairwise disjoint, every hole inside the outer ring and outside the other holes.
class Polygon {
 public:
  /// Validates and builds. `name` names the object in messages (a file, a job key).
  /// Throws std::invalid_argument (naming the ring, the vertex or edge indices, the point and
  /// the rule) unless every ring has >= 3 finite vertices, no two consecutive vertices
  /// coincide, the rings are simple, oriented as above, disjoint and nested as above.
  /// O(n^2) in the total vertex count.
  static Polygon make(Ring outer, std::vector<Ring> holes = {},
                      std::string_view name = "geometry::Polygon::make");

  [[nodiscard]] const Ring& outer() const { return outer_; }
  [[nodiscard]] const std::vector<Ring>& holes() const { return holes_; }
  /// Area of the outer ring minus the holes, m^2 (> 0).
  [[nodiscard]] double area_m2() const;
  /// Every ring as a closed Path of Lines (outer first, then the holes), for distance checks
  /// and plots.
  [[nodiscard]] std::vector<Path> boundary_paths() const;
  /// Distance from p to the nearest boundary edge, m.
  [[nodiscard]] double boundary_distance_m(const Point& p) const;

 private:
  Polygon(Ring outer, std::vector<Ring> holes)
      : outer_(std::move(outer)), holes_(std::move(holes)) {}
  Ring outer_;
  std::vector<Ring> holes_;
};

/// A closed loop of an offset region: an outer boundary (counter-clockwise) or a hole
/// (clockwise), lines and true circular arcs.
struct OffsetLoop {
  Path path;
  bool is_hole = false;
};

/// Options of offset_polygon().
struct OffsetOptions {
  /// Bound on CGAL's approximation of the offset curves (approximated_offset_2), m, > 0.
  double tolerance_m = 1e-7;
};

/// The boundary of the region whose points lie within |distance_m| outside the polygon
/// (distance_m > 0: Minkowski sum with a disc) or at least |distance_m| inside it
/// (distance_m < 0: erosion). Convex corners of a grown region and concave corners of a
/// shrunk one become circular arcs of radius |distance_m|. An erosion may split the region or
/// leave nothing (an empty result). Loops are ordered by CGAL's output (outer boundaries,
/// each followed by its holes). Throws std::invalid_argument unless distance_m is finite and
/// != 0 and tolerance_m is finite and > 0.
std::vector<OffsetLoop> offset_polygon(const Polygon& polygon, double distance_m,
                                       const OffsetOptions& options = {});

/// Which side of the boundary a contour (profile) toolpath runs on.
enum class ContourSide { kOutside, kInside };

/// A contour toolpath: the loops at tool_radius_m from the boundary on `side` (outside: the
/// part is kept; inside: the material inside is removed along the wall).
/// Throws std::invalid_argument unless tool_radius_m is finite and > 0.
std::vector<OffsetLoop> contour_toolpath(const Polygon& polygon, double tool_radius_m,
                                         ContourSide side, const OffsetOptions& options = {});

/// How pocket_toolpath() computes its rings.
enum class PocketRings {
  /// Ring 0 (the finishing pass) with true arcs, arc-exact from Clipper's topology: Clipper's
  /// round-join polyline says which polygon edge or vertex each piece comes from, and the
  /// pieces are rebuilt exactly (lines on the edges' offset lines, arcs of radius d about the
  /// vertices, junctions computed exactly). Each loop is checked against Clipper's polyline
  /// (junctions within chord_tolerance_m + 10 nm of it, or that over sin(a / 2) where two
  /// distant features cross at an angle a, as Clipper's chords cross off the true point; lines
  /// and arcs in its direction, but for chords near a junction; same orientation; area within
  /// 2 (chord_tolerance_m + 10 nm) times its perimeter); a ring that fails a check is
  /// computed by CGAL as in kAllArcs.
  /// Rings k >= 1 (roughing) by Clipper, their round corners as chords within
  /// chord_tolerance_m. The default: about as fast as kAllPolylines.
  kArcFinishPolylineInner,
  /// Ring 0 by CGAL with true arcs (offset_polygon), rings k >= 1 by Clipper as polylines:
  /// the previous default, about 10x slower than kArcFinishPolylineInner.
  kCgalFinishPolylineInner,
  /// Every ring by CGAL with true arcs (offset_polygon): the slow baseline.
  kAllArcs,
  /// Every ring by Clipper as polylines (the fastest; no arcs at all).
  kAllPolylines,
};

/// Options of pocket_toolpath().
struct PocketOptions {
  double tool_radius_m = 0.0;    ///< > 0
  double stepover_m = 0.0;       ///< distance between rings, > 0 and <= 2 tool_radius_m
  std::size_t max_rings = 1000;  ///< >= 1; fewer rings if the region is used up first
  OffsetOptions offset;          ///< for the rings CGAL computes (and ring 0's fallback)
  PocketRings rings = PocketRings::kArcFinishPolylineInner;
  /// For the polyline rings: how much nearer to the walls than its offset a point of a
  /// polyline ring may lie (chord sagitta at round corners plus Clipper's 1 nm rounding), m;
  /// finite and >= 40e-9. Points never lie farther than the offset by more than 4 nm. Also
  /// the chords of the polyline kArcFinishPolylineInner rebuilds ring 0 from.
  double chord_tolerance_m = 1e-6;
};

/// Pocket rings: ring k (k = 0, 1, ...) is the offset of the polygon by -(tool_radius_m + k
/// stepover_m), each computed from the polygon itself (no accumulated error), until a ring
/// is empty or max_rings are made. rings[0] is the finishing pass along the walls and islands.
/// A ring is offset_polygon() (true arcs), the same loops with true arcs rebuilt from
/// Clipper's topology (ring 0 of kArcFinishPolylineInner; loops in Clipper's order: each
/// outer boundary followed by its holes), or, as options.rings selects, the same loops with
/// round corners as polylines (Clipper; same loop order and orientation).
/// Throws std::invalid_argument for a non-positive radius or stepover, stepover_m >
/// 2 tool_radius_m (material would be left between rings), max_rings == 0 or a
/// chord_tolerance_m below 40e-9 m (unless options.rings is kAllArcs).
std::vector<std::vector<OffsetLoop>> pocket_toolpath(const Polygon& polygon,
                                                     const PocketOptions& options);

/// Options of raster_toolpath().
struct RasterOptions {
  double tool_radius_m = 0.0;  ///< > 0
  double pitch_m = 0.0;        ///< largest distance between scan lines, > 0
  double angle_rad = 0.0;      ///< direction of the scan lines from the x axis, finite
  OffsetOptions offset;
};

/// A raster (zig-zag) scan of the region the tool centre may reach (the polygon eroded by
/// tool_radius_m): evenly spaced scan lines at angle_rad, at most pitch_m apart (a scan that
/// would pass through a vertex is nudged by up to 16e-9 (1 + extent) m), covering the
/// eroded region from one extreme to the other, each clipped to it (one Line per inside
/// interval, crossings found exactly on its lines and arcs). Lines alternate direction, in
/// scan order; within one scan line the intervals run in the line's direction. Returns an
/// empty vector if the tool does not fit. Throws std::invalid_argument for a non-positive
/// radius or pitch, a non-finite angle, or more than kMaxRasterLines scan lines.
std::vector<Path> raster_toolpath(const Polygon& polygon, const RasterOptions& options);

}  // namespace quell::geometry
