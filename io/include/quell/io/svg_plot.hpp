#pragma once
/// A small, dependency-free SVG line-plot renderer for engineering reports.
///
/// One call turns a few series into a standalone SVG document: nice 1-2-5 ticks with labels,
/// a light grid, axis labels, a title, a legend inside the data area where it hides the least
/// data (corners first, top right preferred), and polylines clipped to the data area.
/// Output is deterministic (same input, same bytes), so files can be compared; element ids
/// are derived from the input, so several plots can be inlined into one HTML page.
///
/// Pixel units (px) are SVG user units; a plot of width_px x height_px renders at that size.
/// Data units are whatever the series carry; the axis labels should say them ("t_s", "x_m").

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace quell::io {

/// One curve: the points (x[i], y[i]) joined in order.
///
/// A point with a non-finite coordinate (NaN or infinity) is a gap: the line stops before it
/// and starts again after it. An isolated finite point between gaps is drawn as a dot.
struct Series {
  std::string label;  ///< legend text; an empty label keeps the series out of the legend
  std::vector<double> x, y;
  /// Any SVG colour ("#0072B2", "black"); empty picks the next colour of the Okabe-Ito
  /// colour-blind-safe palette by series index.
  std::string color = "";
  double width_px = 1.5;  ///< stroke width, px, finite and > 0
  bool dashed = false;
  bool markers = false;  ///< a small dot at every point (one per pixel at most)
};

/// Axis limits left empty are chosen from the data (finite points of all series and the
/// reference lines), widened to the nearest tick, so the ticks cover the data.
struct PlotOptions {
  std::string title, x_label, y_label;
  int width_px = 640, height_px = 480;  ///< whole image, px, each >= 100
  /// Same pixels per data unit on both axes (for XY trajectories): one axis range is widened
  /// about its centre, possibly beyond given limits, and both axes share one tick step.
  bool equal_aspect = false;
  /// Fixed limits in data units; finite, and x_min < x_max, y_min < y_max when both given.
  std::optional<double> x_min, x_max, y_min, y_max;
  /// Horizontal dashed grey lines at these y values (for example a 5 % level), labelled
  /// with their value at the left edge; finite.
  std::vector<double> y_reference_lines;
  bool legend = true;  ///< draw the legend (if any series has a label)
};

/// Renders the series as a standalone SVG 1.1 document (UTF-8, with xmlns and viewBox).
///
/// Long series are decimated without visible change: within every pixel column a run of
/// consecutive points keeps only its first, last and extreme points, so a 100 000-point
/// signal costs a few thousand points in the file. Parts outside the view are cut off.
/// Text is XML-escaped. Tick labels with very large or small magnitudes share a power of
/// ten shown after the axis label, e.g. "error_m [×10⁻⁶]".
///
/// Throws std::invalid_argument (naming the series or option, the value and the rule) if
/// width_px or height_px < 100, a series has x.size() != y.size() or width_px not finite and
/// > 0, a limit or reference line is not finite, x_min >= x_max or y_min >= y_max, a single
/// given limit lies beyond all data on its side, or no series has a point with both
/// coordinates finite.
std::string render_svg_plot(const std::vector<Series>& series, const PlotOptions& options);

/// render_svg_plot written to `path` with write_file_atomic (whole file or nothing).
/// Throws what render_svg_plot and write_file_atomic throw; nothing is written on bad input.
void write_svg_plot(const std::filesystem::path& path, const std::vector<Series>& series,
                    const PlotOptions& options);

}  // namespace quell::io
