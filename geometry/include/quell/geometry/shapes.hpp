#pragma once
/// Shape generators for the trajectory studies and scanning (SI units: m, rad).
///
/// "Departure angle" (DIGEST §4) is the direction of the initial tangent, measured from the
/// x axis (the low-mode axis) counter-clockwise.

#include <cstddef>

#include "quell/geometry/path.hpp"

namespace quell::geometry {

/// A full circle as one Arc of sweep +-2 pi around `center` (m) whose initial tangent points
/// at departure_angle_rad. Counter-clockwise the start point is at angle
/// departure_angle_rad - pi/2 on the circle, clockwise at departure_angle_rad + pi/2. The path
/// is closed and tangent-continuous at its start/end.
/// Throws std::invalid_argument unless radius_m is finite and > 0 and departure_angle_rad
/// and center are finite.
Path circle(double radius_m, double departure_angle_rad,
            Direction dir = Direction::kCounterClockwise, const Point& center = Point::Zero());

/// A closed square of four Lines starting (and ending exactly) at `start` (m): the first side
/// runs in direction departure_angle_rad, then the path turns left (counter-clockwise) or
/// right (clockwise) by pi/2 at each corner. corner_indices() gives {1, 2, 3};
/// has_closing_corner() is true. Throws std::invalid_argument unless side_m is finite and
/// > 0 and departure_angle_rad and start are finite.
Path square(double side_m, double departure_angle_rad, Direction dir = Direction::kCounterClockwise,
            const Point& start = Point::Zero());

/// Largest number of scan lines raster() builds.
inline constexpr std::size_t kMaxRasterLines = 1'000'000;

/// Number of scan lines raster() builds: floor(height_m / pitch_m + 1e-9) + 1. The 1e-9
/// absorbs rounding (0.3 / 0.1 gives 4 lines). Same preconditions as raster().
std::size_t raster_line_count(double width_m, double height_m, double pitch_m);

/// A zig-zag (boustrophedon) scan from `origin` (m): raster_line_count() scan lines of length
/// width_m along u = (cos angle_rad, sin angle_rad), line k offset by k pitch_m along the left
/// normal v = (-sin angle_rad, cos angle_rad), even lines running +u and odd lines -u, joined
/// by step-over Lines of length pitch_m along v. The last line lies at (n - 1) pitch_m <=
/// height_m, so a remainder of the height below one pitch is not scanned. Length is
/// n width_m + (n - 1) pitch_m; segments alternate scan, step, scan, ... (2n - 1 in all).
/// Throws std::invalid_argument unless width_m, height_m, pitch_m are finite and > 0,
/// pitch_m <= height_m, the line count is <= kMaxRasterLines, and angle_rad and origin are
/// finite.
Path raster(double width_m, double height_m, double pitch_m, double angle_rad = 0.0,
            const Point& origin = Point::Zero());

}  // namespace quell::geometry
