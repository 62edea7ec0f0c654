#pragma once
// Arc-exact polygon offsets from Clipper's topology: Clipper's round-join polyline says which
// boundary feature (an edge or a vertex of the polygon) each piece of the offset comes from;
// the pieces are rebuilt exactly from the polygon (lines on the edges' offset lines, arcs of
// radius |d| about the vertices) and joined at exactly computed junctions. Every loop is
// checked against Clipper's polyline; a ring that fails a check is computed by CGAL instead.
// Private to the geometry module.

#include <optional>
#include <string>
#include <vector>

#include "quell/geometry/polygon.hpp"

namespace quell::geometry::detail {

/// What arc_offset_polygon() did.
struct ArcOffsetReport {
  bool fell_back = false;  ///< true if the ring was computed by CGAL (offset_polygon)
  std::string reason;      ///< the check that failed (empty if none)
};

/// Test hooks of arc_offset_polygon(); the defaults change nothing.
struct ArcOffsetHooks {
  /// Added to every junction before the checks (a junction moved by more than the chord
  /// tolerance must fail them).
  Point junction_shift_m = Point::Zero();
};

/// The offset of the polygon by distance_m from Clipper's topology, or nullopt with the
/// failed check in *reason. The caller has validated distance_m (finite, != 0). Throws as
/// clipper_offset_loops() (chord_tolerance_m finite and >= 10 kClipperRounding_m).
std::optional<std::vector<OffsetLoop>> snapped_offset(const Polygon& polygon, double distance_m,
                                                      double chord_tolerance_m, std::string* reason,
                                                      const ArcOffsetHooks& hooks = {});

/// offset_polygon()'s loops (same orientation, true arcs, lines and arcs exact up to rounding
/// of doubles) by snapped_offset(), or, if a check fails, by offset_polygon(polygon,
/// distance_m, cgal) itself; *report (if given) says which. Loops come in Clipper's order
/// (outer boundaries, each followed by its holes), which is not always CGAL's.
std::vector<OffsetLoop> arc_offset_polygon(const Polygon& polygon, double distance_m,
                                           double chord_tolerance_m, const OffsetOptions& cgal,
                                           ArcOffsetReport* report = nullptr,
                                           const ArcOffsetHooks& hooks = {});

}  // namespace quell::geometry::detail
