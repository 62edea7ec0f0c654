#pragma once
// The Clipper adapter (libpolyclipping, Clipper 6.4): polygon offsets whose round corners are
// polylines. Used for the inner (roughing) rings of a pocket, where it is much faster than
// CGAL's exact arcs. Private to the geometry module.

#include <string_view>
#include <vector>

#include "quell/geometry/polygon.hpp"

namespace quell::geometry::detail {

/// Clipper's integer unit, m: coordinates are rounded to 1 nm.
inline constexpr double kClipperUnit_m = 1e-9;
/// Bound on the rounding of Clipper's integer coordinates (input vertices, offset vertices and
/// the intersections of its Boolean step: each within one unit), m.
inline constexpr double kClipperRounding_m = 4.0 * kClipperUnit_m;

/// Throws "<where>: <name> = v m must be >= 4e-08 m ..." unless value is finite and >= 10
/// kClipperRounding_m.
void require_chord_tolerance(std::string_view where, std::string_view name, double value);

/// offset_polygon() computed by Clipper with round joins: the same loops (outer boundaries
/// counter-clockwise, each followed by its holes clockwise) but every arc is a polyline whose
/// vertices lie on the arc (within rounding). A point of a loop lies nearer to the polygon
/// than |distance_m| by at most chord_tolerance_m (chord sagitta plus rounding) and farther by
/// at most kClipperRounding_m. The caller has validated distance_m (finite, != 0).
/// Throws std::invalid_argument unless chord_tolerance_m is finite and >= 10
/// kClipperRounding_m, or if a coordinate of the polygon exceeds Clipper's integer range.
std::vector<OffsetLoop> clipper_offset_polygon(const Polygon& polygon, double distance_m,
                                               double chord_tolerance_m);

/// One loop of clipper_offset_polygon() as its vertices (m, rounded to 1 nm, no two
/// consecutive ones equal, the closing edge implied), oriented as there.
struct ClipperLoop {
  std::vector<Point> points;
  bool is_hole = false;
};

/// clipper_offset_polygon()'s loops as vertex rings (same order, orientation, preconditions
/// and errors).
std::vector<ClipperLoop> clipper_offset_loops(const Polygon& polygon, double distance_m,
                                              double chord_tolerance_m);

}  // namespace quell::geometry::detail
