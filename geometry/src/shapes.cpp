#include "quell/geometry/shapes.hpp"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "checks.hpp"
#include "quell/core/units.hpp"

namespace quell::geometry {

Path circle(double radius_m, double departure_angle_rad, Direction dir, const Point& center) {
  constexpr std::string_view kWhere = "geometry::circle";
  require_positive(kWhere, "radius_m", radius_m, "m");
  require_finite(kWhere, "departure_angle_rad", departure_angle_rad, "rad");
  detail::require_finite_point(kWhere, "center", center);
  // The tangent of a counter-clockwise circle at angle a points at a + pi/2; clockwise a - pi/2.
  const bool ccw = dir == Direction::kCounterClockwise;
  const double start_angle = departure_angle_rad + (ccw ? -0.5 * kPi : 0.5 * kPi);
  return Path::from_segments(
      {Segment(Arc{center, radius_m, start_angle, ccw ? kTwoPi : -kTwoPi}, kWhere)});
}

Path square(double side_m, double departure_angle_rad, Direction dir, const Point& start) {
  constexpr std::string_view kWhere = "geometry::square";
  require_positive(kWhere, "side_m", side_m, "m");
  require_finite(kWhere, "departure_angle_rad", departure_angle_rad, "rad");
  detail::require_finite_point(kWhere, "start", start);
  const Point u(std::cos(departure_angle_rad), std::sin(departure_angle_rad));
  // Left normal for counter-clockwise, right normal for clockwise.
  const Point v = dir == Direction::kCounterClockwise ? Point(-u.y(), u.x()) : Point(u.y(), -u.x());
  const Point corners[5] = {start, start + side_m * u, start + side_m * (u + v), start + side_m * v,
                            start};  // the last corner is the start, exactly
  std::vector<Segment> sides;
  sides.reserve(4);
  for (int k = 0; k < 4; ++k) sides.emplace_back(Line{corners[k], corners[k + 1]}, kWhere);
  return Path::from_segments(std::move(sides));
}

std::size_t raster_line_count(double width_m, double height_m, double pitch_m) {
  constexpr std::string_view kWhere = "geometry::raster";
  require_positive(kWhere, "width_m", width_m, "m");
  require_positive(kWhere, "height_m", height_m, "m");
  require_positive(kWhere, "pitch_m", pitch_m, "m");
  if (pitch_m > height_m)
    fail_input(kWhere, "pitch_m = " + format_number(pitch_m) +
                           " m must be <= height_m = " + format_number(height_m) + " m");
  const double lines = std::floor(height_m / pitch_m + 1e-9) + 1.0;
  if (lines > static_cast<double>(kMaxRasterLines))
    fail_input(kWhere, "height_m / pitch_m = " + format_number(height_m / pitch_m) +
                           " gives more than " + std::to_string(kMaxRasterLines) + " lines");
  return static_cast<std::size_t>(lines);
}

Path raster(double width_m, double height_m, double pitch_m, double angle_rad,
            const Point& origin) {
  constexpr std::string_view kWhere = "geometry::raster";
  const std::size_t n = raster_line_count(width_m, height_m, pitch_m);
  require_finite(kWhere, "angle_rad", angle_rad, "rad");
  detail::require_finite_point(kWhere, "origin", origin);
  const Point u(std::cos(angle_rad), std::sin(angle_rad));
  const Point v(-u.y(), u.x());
  std::vector<Segment> segs;
  segs.reserve(2 * n - 1);
  for (std::size_t k = 0; k < n; ++k) {
    // Each point is computed from the origin, so no error accumulates along the scan.
    const Point base = origin + (static_cast<double>(k) * pitch_m) * v;
    const bool forward = k % 2 == 0;
    const Point a = forward ? base : Point(base + width_m * u);
    const Point b = forward ? Point(base + width_m * u) : base;
    if (k > 0) segs.emplace_back(Line{segs.back().end(), a}, kWhere);
    segs.emplace_back(Line{a, b}, kWhere);
  }
  return Path::from_segments(std::move(segs));
}

}  // namespace quell::geometry
