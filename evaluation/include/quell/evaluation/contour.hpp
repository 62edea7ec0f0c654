#pragma once
/// Contour error: how far a machine's response strays from the desired path.
///
/// Contour error is the distance from each response sample to the NEAREST point of the
/// desired path (geometry::Path::closest), not the time-synchronised tracking error: a
/// machine that lags along the path but stays on it has no contour error.

#include <cstddef>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "quell/core/signal.hpp"
#include "quell/geometry/path.hpp"
#include "quell/geometry/path_index.hpp"

namespace quell::evaluation {

/// Which samples are scored: those with window_start_s <= t <= window_end_s.
struct Window {
  double start_s = -std::numeric_limits<double>::infinity();
  double end_s = std::numeric_limits<double>::infinity();
};

/// The samples of `response` inside `window`: indices [first, last) (first == last when none).
/// Uses the same inclusive test as every scorer here, t_k = t0 + k dt in [start_s, end_s].
std::pair<std::size_t, std::size_t> window_range(const Trajectory& response, const Window& window);

struct ContourStats {
  double max_m = 0.0;
  double mean_m = 0.0;
  double rms_m = 0.0;
  double p99_m = 0.0;  ///< 99th percentile (nearest rank) of the sample errors
  std::size_t samples = 0;
};

/// Per-sample contour error (m) of the first two axes of `response` against `path`, for the
/// samples inside `window` (in time order). A path of more than kIndexedSegments segments is
/// queried through a geometry::PathIndex (hinted with the previous sample's segment) instead
/// of segment by segment: the same errors, bit for bit. Throws std::invalid_argument for a
/// response with fewer than 2 axes, an invalid response, or an empty window.
std::vector<double> contour_errors(const Trajectory& response, const geometry::Path& path,
                                   const Window& window = {});

/// Paths longer than this (segments) are indexed by contour_errors() and contour_error().
inline constexpr std::size_t kIndexedSegments = 32;

/// contour_errors() against an index built once (many responses against one long path).
std::vector<double> contour_errors(const Trajectory& response, const geometry::PathIndex& index,
                                   const Window& window = {});

/// Statistics of contour_errors().
ContourStats contour_error(const Trajectory& response, const geometry::Path& path,
                           const Window& window = {});

/// Statistics of any non-empty set of errors (max, mean, RMS, P99).
ContourStats summarize(std::vector<double> errors);
/// summarize() without a copy: reorders `errors` (the P99 selection). Throws when empty.
ContourStats summarize_in_place(std::span<double> errors);

/// contour_errors() into `out` (resized; no allocation once it is large enough), with
/// geometry::Path::distance (angle-free, O(1) on a circle). Same throws as contour_errors().
void contour_errors_into(const Trajectory& response, const geometry::Path& path,
                         const Window& window, std::vector<double>& out);

/// Circle metrics of the first two axes of a response, over the window.
struct CircleStats {
  double nominal_radius_m = 0.0;
  double r_min_m = 0.0;            ///< min distance from the nominal centre
  double r_max_m = 0.0;            ///< max distance from the nominal centre
  double radius_envelope_m = 0.0;  ///< r_max - r_min about the nominal centre (report FIGS. 49-51)
  double max_radius_deviation_m = 0.0;  ///< max |r - nominal radius| about the nominal centre
  double lsq_center_x_m = 0.0;          ///< least-squares circle centre (geometric fit)
  double lsq_center_y_m = 0.0;
  double lsq_radius_m = 0.0;
  /// ISO 230-4 circular deviation G: radial width of the band between the two circles about
  /// the least-squares centre that enclose the response.
  double circular_deviation_m = 0.0;
  /// ISO 230-4 radial deviation F about the nominal centre: r_min - R and r_max - R.
  double radial_deviation_min_m = 0.0;
  double radial_deviation_max_m = 0.0;
  std::size_t samples = 0;  ///< response samples scored
};

/// Throws std::invalid_argument for fewer than 3 samples in the window, a non-positive
/// nominal radius or a non-finite centre.
CircleStats circle_metrics(const Trajectory& response, const geometry::Point& nominal_center,
                           double nominal_radius_m, const Window& window = {});

/// ISO 230-4 bidirectional circular test: one trace counter-clockwise, one clockwise, of the
/// same nominal circle.
struct BidirectionalCircleStats {
  CircleStats ccw;  ///< the counter-clockwise trace alone (G about its own centre)
  CircleStats cw;   ///< the clockwise trace alone
  /// Least-squares circle of both traces together.
  double lsq_center_x_m = 0.0;
  double lsq_center_y_m = 0.0;
  double lsq_radius_m = 0.0;
  /// Bidirectional circular deviation G(b): radial range of both traces about their common
  /// least-squares centre (>= max(ccw G, cw G) up to the centre shift).
  double circular_deviation_m = 0.0;
  /// Mean bidirectional radial deviation: lsq_radius_m - nominal radius.
  double mean_radial_deviation_m = 0.0;
};

/// Both traces scored over their own windows. Same throws as circle_metrics() for either.
BidirectionalCircleStats bidirectional_circle_metrics(const Trajectory& ccw,
                                                      const Window& ccw_window,
                                                      const Trajectory& cw, const Window& cw_window,
                                                      const geometry::Point& nominal_center,
                                                      double nominal_radius_m);

/// Vibration left after the command has come to rest at time rest_s: the largest distance of
/// the response from the command's final point, overall and per axis, over t >= rest_s.
struct ResidualStats {
  double rest_s = 0.0;
  double max_m = 0.0;
  std::vector<double> per_axis_max_m;
};

/// Throws std::invalid_argument when the axis counts, lengths or time grids differ, or no sample
/// lies at or after rest_s.
ResidualStats residual_after(const Trajectory& response, const Trajectory& command, double rest_s);

}  // namespace quell::evaluation
