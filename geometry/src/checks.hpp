#pragma once
// Validation helpers private to the geometry module.

#include <cmath>
#include <string>
#include <string_view>

#include "quell/core/validate.hpp"
#include "quell/geometry/segment.hpp"

namespace quell::geometry::detail {

// "(x, y)". Built by appending: `"(" + std::string` trips a GCC 12 -Wrestrict false positive.
inline std::string format_point(const Point& p) {
  std::string out(1, '(');
  out.append(format_number(p.x())).append(", ").append(format_number(p.y())).push_back(')');
  return out;
}

// Throws "<where>: <name> = (x, y) m must be finite" unless both coordinates are finite.
inline void require_finite_point(std::string_view where, std::string_view name, const Point& p) {
  if (!std::isfinite(p.x()) || !std::isfinite(p.y()))
    fail_input(where, std::string(name) + " = " + format_point(p) + " m must be finite");
}

// Throws unless sweep_rad is finite and 0 < |sweep_rad| <= 2 pi.
void require_sweep(std::string_view where, double sweep_rad);

// Throws unless s_m is finite and in [0, length_m].
inline void require_arc_length(std::string_view where, double s_m, double length_m) {
  require_in_range(where, "s_m", s_m, 0.0, true, length_m, true, "m");
}

}  // namespace quell::geometry::detail
