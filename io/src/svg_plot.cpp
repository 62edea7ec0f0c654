#include "quell/io/svg_plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <string>
#include <string_view>

#include "quell/core/validate.hpp"
#include "quell/io/file.hpp"
#include "quell/io/html.hpp"

namespace quell::io {
namespace {

constexpr std::string_view kWhere = "quell::io::render_svg_plot";

// Typography and layout, all in px. kCharWidth is the average advance of a character in em
// (digits of DejaVu Sans are 0.636 em, Helvetica's 0.556 em); it only sizes margins and boxes.
constexpr double kTitleFont = 16.0;
constexpr double kLabelFont = 13.0;
constexpr double kTickFont = 12.0;
constexpr double kLegendFont = 12.0;
constexpr double kRefFont = 11.0;
constexpr double kCharWidth = 0.62;
constexpr double kPad = 10.0;          // image edge to outermost text
constexpr double kTickLength = 5.0;    // outward tick marks
constexpr double kTickGap = 3.0;       // tick mark to its label
constexpr double kMinXSpacing = 64.0;  // least distance between x ticks
constexpr double kMinYSpacing = 42.0;  // least distance between y ticks
constexpr double kMaxTicks = 11.0;     // most ticks on one axis
constexpr double kCutMargin = 12.0;    // geometry is cut this far outside the data area

constexpr std::string_view kFrameColor = "#333333";
constexpr std::string_view kGridColor = "#e6e6e6";
constexpr std::string_view kTextColor = "#222222";
constexpr std::string_view kReferenceColor = "#7f7f7f";

// Okabe & Ito (2008), the colour-blind-safe qualitative palette; its yellow is left out
// because it is too faint for thin lines on white.
constexpr std::array<std::string_view, 7> kPalette = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                      "#E69F00", "#56B4E9", "#000000"};

struct Point {
  double x, y;  // px
};

// ---------------------------------------------------------------------------------------------
// Text and numbers.

/// Number of code points of UTF-8 text (continuation bytes are not counted).
std::size_t utf8_length(std::string_view s) {
  return static_cast<std::size_t>(std::count_if(
      s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

double text_width(std::string_view s, double font_px) {
  return static_cast<double>(utf8_length(s)) * kCharWidth * font_px;
}

/// A pixel coordinate with at most two decimals and no trailing zeros.
std::string fmt_px(double v) {
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.2f", v);
  std::string s(buf);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

/// "×10⁻⁶" for e = -6.
std::string power_of_ten(int e) {
  static constexpr std::array<std::string_view, 10> kSuperDigits = {
      "\u2070", "\u00B9", "\u00B2", "\u00B3", "\u2074",
      "\u2075", "\u2076", "\u2077", "\u2078", "\u2079"};
  std::string s = "\u00D710";
  if (e < 0) s += "\u207B";
  for (char c : std::to_string(std::abs(e))) s += kSuperDigits[static_cast<std::size_t>(c - '0')];
  return s;
}

// ---------------------------------------------------------------------------------------------
// Ticks.

/// A 1-2-5 step m * 10^e.
struct NiceStep {
  int mantissa;  // 1, 2 or 5
  int exponent;
  [[nodiscard]] double value() const { return mantissa * std::pow(10.0, exponent); }
  [[nodiscard]] NiceStep next() const {
    if (mantissa == 1) return {2, exponent};
    if (mantissa == 2) return {5, exponent};
    return {1, exponent + 1};
  }
};

/// The largest nice step <= v (v > 0).
NiceStep nice_floor(double v) {
  const int e = static_cast<int>(std::floor(std::log10(v)));
  const double m = v / std::pow(10.0, e);
  if (m >= 5.0) return {5, e};
  if (m >= 2.0) return {2, e};
  return {1, e};
}

struct Ticks {
  double lo = 0.0, hi = 1.0;  // axis range, data units
  NiceStep step{1, 0};
  std::vector<double> values;
  std::vector<std::string> labels;
  int exponent = 0;  // labels show value / 10^exponent
  double max_label_width = 0.0;
};

/// Ticks at the multiples of `step` inside [lo, hi], with labels.
Ticks make_ticks(double lo, double hi, NiceStep step) {
  Ticks t;
  t.lo = lo;
  t.hi = hi;
  t.step = step;
  const double s = step.value();
  const double k0 = std::ceil(lo / s - 1e-9);
  const double k1 = std::floor(hi / s + 1e-9);
  double magnitude = 0.0;
  for (double k = k0; k <= k1 && t.values.size() < 10000; k += 1.0) {
    t.values.push_back(k * s);
    magnitude = std::max(magnitude, std::abs(k * s));
  }
  // Very large or small labels share an engineering power of ten.
  if (magnitude >= 1e5 || (magnitude > 0.0 && magnitude < 1e-2))
    t.exponent = 3 * static_cast<int>(std::floor(std::floor(std::log10(magnitude)) / 3.0));
  const int decimals = std::max(0, t.exponent - step.exponent);
  const double scale = std::pow(10.0, -t.exponent);
  for (double v : t.values) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.*f", decimals, v * scale);
    std::string label(buf);
    if (label[0] == '-' && label.find_first_not_of("-0.") == std::string::npos)
      label.erase(0, 1);  // "-0" and "-0.0" are zero
    t.max_label_width = std::max(t.max_label_width, text_width(label, kTickFont));
    t.labels.push_back(std::move(label));
  }
  return t;
}

/// Least tick distance in px that keeps the labels of `t` apart and the ticks on an axis of
/// `length_px` at most kMaxTicks.
double needed_spacing(const Ticks& t, bool horizontal, double length_px) {
  // Short axes (small images) may set ticks closer, down to a third of their length.
  const double most = length_px / (kMaxTicks - 1.0);
  const double least = length_px / 3.0;
  return horizontal ? std::max({std::min(kMinXSpacing, least), t.max_label_width + 16.0, most})
                    : std::max({std::min(kMinYSpacing, least), kTickFont + 6.0, most});
}

/// One axis range before ticks: given limits win, open ends are snapped to a tick.
struct AxisRange {
  double lo, hi;
  bool fixed_lo, fixed_hi;
};

double snap_lo(const AxisRange& r, double s) {
  return r.fixed_lo ? r.lo : std::floor(r.lo / s + 1e-9) * s;
}
double snap_hi(const AxisRange& r, double s) {
  return r.fixed_hi ? r.hi : std::ceil(r.hi / s - 1e-9) * s;
}

/// The densest 1-2-5 ticks whose labels fit on an axis of `length_px`.
Ticks choose_ticks(const AxisRange& r, double length_px, bool horizontal) {
  const double range = r.hi - r.lo;
  NiceStep step = nice_floor(range * kMinYSpacing / std::max(length_px, 1.0) / 10.0);
  Ticks last_with_ticks;
  for (int i = 0; i < 60; ++i, step = step.next()) {
    const double s = step.value();
    const double lo = snap_lo(r, s);
    const double hi = snap_hi(r, s);
    Ticks t = make_ticks(lo, hi, step);
    const double spacing = length_px * s / (hi - lo);
    // Coarser steps only lose ticks: the first step that fits is the answer, unless it left
    // no tick inside a narrow fixed range, then the last one that had one.
    if (spacing >= needed_spacing(t, horizontal, length_px))
      return t.values.empty() ? last_with_ticks : t;
    if (!t.values.empty()) last_with_ticks = std::move(t);
  }
  return last_with_ticks;
}

// ---------------------------------------------------------------------------------------------
// Geometry.

/// Liang-Barsky: cuts segment a-b to the rectangle; false if nothing remains.
bool clip_segment(Point& a, Point& b, double x0, double y0, double x1, double y1, bool& a_cut,
                  bool& b_cut) {
  double t0 = 0.0, t1 = 1.0;
  const double dx = b.x - a.x, dy = b.y - a.y;
  const std::array<double, 4> p = {-dx, dx, -dy, dy};
  const std::array<double, 4> q = {a.x - x0, x1 - a.x, a.y - y0, y1 - a.y};
  for (std::size_t i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0.0) {
      if (t > t1) return false;
      t0 = std::max(t0, t);
    } else {
      if (t < t0) return false;
      t1 = std::min(t1, t);
    }
  }
  const Point a0 = a;
  a_cut = t0 > 0.0;
  b_cut = t1 < 1.0;
  if (a_cut) a = {a0.x + t0 * dx, a0.y + t0 * dy};
  if (b_cut) b = {a0.x + t1 * dx, a0.y + t1 * dy};
  return true;
}

/// Keeps, for every run of consecutive points in one pixel column, its first and last point
/// and the points of least and greatest x and y, in their original order. Lines drawn
/// through the kept points cover the same pixels as lines through all of them.
std::vector<Point> decimate(const std::vector<Point>& pts) {
  std::vector<Point> out;
  const std::size_t n = pts.size();
  std::size_t i = 0;
  while (i < n) {
    const double column = std::floor(pts[i].x);
    std::size_t j = i;
    std::array<std::size_t, 6> keep = {i, i, i, i, i, i};  // first, last, min/max x, min/max y
    while (j + 1 < n && std::floor(pts[j + 1].x) == column) {
      ++j;
      if (pts[j].x < pts[keep[2]].x) keep[2] = j;
      if (pts[j].x > pts[keep[3]].x) keep[3] = j;
      if (pts[j].y < pts[keep[4]].y) keep[4] = j;
      if (pts[j].y > pts[keep[5]].y) keep[5] = j;
    }
    keep[1] = j;
    std::sort(keep.begin(), keep.end());
    for (std::size_t k = 0; k < keep.size(); ++k)
      if (k == 0 || keep[k] != keep[k - 1]) out.push_back(pts[keep[k]]);
    i = j + 1;
  }
  return out;
}

/// Whether segment a-b touches the rectangle.
bool segment_hits(Point a, Point b, double x0, double y0, double x1, double y1) {
  bool a_cut = false, b_cut = false;
  return clip_segment(a, b, x0, y0, x1, y1, a_cut, b_cut);
}

// ---------------------------------------------------------------------------------------------
// Validation and data extent.

std::string series_prefix(const std::vector<Series>& series, std::size_t i) {
  std::string s = "series[" + std::to_string(i) + "]";
  if (!series[i].label.empty()) s += " '" + series[i].label + "'";
  return s + ": ";
}

void validate(const std::vector<Series>& series, const PlotOptions& o) {
  if (o.width_px < 100)
    fail_input(kWhere, "options.width_px = " + std::to_string(o.width_px) + " px must be >= 100");
  if (o.height_px < 100)
    fail_input(kWhere, "options.height_px = " + std::to_string(o.height_px) + " px must be >= 100");
  const auto check_pair = [](const std::optional<double>& lo, const std::optional<double>& hi,
                             std::string_view axis) {
    const std::string a(axis);
    if (lo) require_finite(kWhere, "options." + a + "_min", *lo);
    if (hi) require_finite(kWhere, "options." + a + "_max", *hi);
    if (lo && hi && !(*lo < *hi))
      fail_input(kWhere, "options." + a + "_min = " + format_number(*lo) + " must be < options." +
                             a + "_max = " + format_number(*hi));
  };
  check_pair(o.x_min, o.x_max, "x");
  check_pair(o.y_min, o.y_max, "y");
  for (std::size_t k = 0; k < o.y_reference_lines.size(); ++k)
    require_finite(kWhere, "options.y_reference_lines[" + std::to_string(k) + "]",
                   o.y_reference_lines[k]);
  bool any_finite = false;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const Series& s = series[i];
    if (s.x.size() != s.y.size())
      fail_input(kWhere, series_prefix(series, i) + "x.size() = " + std::to_string(s.x.size()) +
                             " and y.size() = " + std::to_string(s.y.size()) + " must be equal");
    require_positive(kWhere, series_prefix(series, i) + "width_px", s.width_px, "px");
    for (std::size_t k = 0; k < s.x.size() && !any_finite; ++k)
      any_finite = std::isfinite(s.x[k]) && std::isfinite(s.y[k]);
  }
  if (!any_finite)
    fail_input(kWhere, "no point with finite x and y in " + std::to_string(series.size()) +
                           " series; there is nothing to plot");
}

bool within(double v, const std::optional<double>& lo, const std::optional<double>& hi) {
  return (!lo || v >= *lo) && (!hi || v <= *hi);
}

/// The axis range from the data and the given limits. `data_lo`/`data_hi` is the extent of
/// the finite data on this axis.
AxisRange resolve_range(double data_lo, double data_hi, const std::optional<double>& lo,
                        const std::optional<double>& hi, std::string_view axis) {
  AxisRange r{lo.value_or(data_lo), hi.value_or(data_hi), lo.has_value(), hi.has_value()};
  const std::string a(axis);
  if (r.lo > r.hi) {
    if (lo)
      fail_input(kWhere, "options." + a + "_min = " + format_number(*lo) +
                             " is above all data (largest " + a + " = " + format_number(data_hi) +
                             "); give options." + a + "_max as well");
    fail_input(kWhere, "options." + a + "_max = " + format_number(*hi) +
                           " is below all data (smallest " + a + " = " + format_number(data_lo) +
                           "); give options." + a + "_min as well");
  }
  const double magnitude = std::max(std::abs(r.lo), std::abs(r.hi));
  if (r.hi - r.lo <= 1e-12 * magnitude) {
    if (lo && hi)
      fail_input(kWhere, "options." + a + "_min = " + format_number(*lo) + " and options." + a +
                             "_max = " + format_number(*hi) +
                             " differ by less than 1e-12 of their size; they cannot be resolved");
    // A constant: open a window around it (the open ends move).
    const double d = magnitude == 0.0 ? 1.0 : 0.1 * magnitude;
    if (!r.fixed_lo) r.lo -= d;
    if (!r.fixed_hi) r.hi += d;
  }
  if (!std::isfinite(r.hi - r.lo))
    fail_input(kWhere, a + " range [" + format_number(r.lo) + ", " + format_number(r.hi) +
                           "] is too wide to plot");
  return r;
}

/// FNV-1a, to derive an id that differs between plots but not between runs.
struct Hasher {
  std::uint64_t h = 1469598103934665603ULL;
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ULL;
  }
  void str(std::string_view s) {
    bytes(s.data(), s.size());
    bytes("\0", 1);
  }
  void num(double v) { bytes(&v, sizeof v); }
};

std::string plot_id(const std::vector<Series>& series, const PlotOptions& o) {
  Hasher h;
  h.str(o.title);
  h.str(o.x_label);
  h.str(o.y_label);
  h.num(o.width_px);
  h.num(o.height_px);
  for (const auto& s : series) {
    h.str(s.label);
    h.str(s.color);
    if (!s.x.empty()) h.bytes(s.x.data(), s.x.size() * sizeof(double));
    if (!s.y.empty()) h.bytes(s.y.data(), s.y.size() * sizeof(double));
  }
  char buf[32];
  std::snprintf(buf, sizeof(buf), "quell-plot-%016llx", static_cast<unsigned long long>(h.h));
  return buf;
}

// ---------------------------------------------------------------------------------------------
// Layout.

/// Data area in px and the data-to-pixel map.
struct Frame {
  double left, top, right, bottom;  // px
  Ticks x, y;
  [[nodiscard]] double sx() const { return (right - left) / (x.hi - x.lo); }
  [[nodiscard]] double sy() const { return (bottom - top) / (y.hi - y.lo); }
  [[nodiscard]] Point map(double xv, double yv) const {
    return {left + (xv - x.lo) * sx(), bottom - (yv - y.lo) * sy()};
  }
};

/// Ticks for equal scales: one step on both axes and the smaller scale for both, the other
/// axis widened about its centre.
void choose_equal_ticks(const AxisRange& xr, const AxisRange& yr, double w, double h, Ticks& tx,
                        Ticks& ty) {
  tx = choose_ticks(xr, w, true);
  ty = choose_ticks(yr, h, false);
  NiceStep step = tx.step.value() >= ty.step.value() ? tx.step : ty.step;
  for (int i = 0; i < 40; ++i, step = step.next()) {
    const double s = step.value();
    double xlo = snap_lo(xr, s), xhi = snap_hi(xr, s);
    double ylo = snap_lo(yr, s), yhi = snap_hi(yr, s);
    const double scale_x = w / (xhi - xlo), scale_y = h / (yhi - ylo);
    const double scale = std::min(scale_x, scale_y);
    if (scale_x > scale) {
      const double c = 0.5 * (xlo + xhi), half = 0.5 * w / scale;
      xlo = c - half;
      xhi = c + half;
    } else {
      const double c = 0.5 * (ylo + yhi), half = 0.5 * h / scale;
      ylo = c - half;
      yhi = c + half;
    }
    tx = make_ticks(xlo, xhi, step);
    ty = make_ticks(ylo, yhi, step);
    const double spacing = s * scale;
    if (spacing >= needed_spacing(tx, true, w) && spacing >= needed_spacing(ty, false, h)) return;
  }
}

Frame layout(const AxisRange& xr, const AxisRange& yr, const PlotOptions& o) {
  const double width = o.width_px, height = o.height_px;
  Frame f{};
  f.top = o.title.empty() ? 16.0 : kPad + kTitleFont + 12.0;
  f.bottom = height - (kPad + (o.x_label.empty() ? 0.0 : kLabelFont + 8.0) + kTickFont + kTickGap +
                       kTickLength + 2.0);
  const double label_band = kPad + (o.y_label.empty() ? 0.0 : kLabelFont + 10.0);
  double left_margin = label_band + kTickLength + kTickGap + 3.0 * kCharWidth * kTickFont;
  double right_margin = 18.0;
  // Tick labels decide the margins and the margins the ticks: iterate to a fixed point.
  for (int iteration = 0; iteration < 6; ++iteration) {
    f.left = left_margin;
    f.right = width - right_margin;
    // Keep a usable data area on tiny images.
    if (f.right - f.left < 20.0) f.right = f.left + 20.0;
    if (f.bottom - f.top < 20.0) f.bottom = f.top + 20.0;
    if (o.equal_aspect) {
      choose_equal_ticks(xr, yr, f.right - f.left, f.bottom - f.top, f.x, f.y);
    } else {
      f.y = choose_ticks(yr, f.bottom - f.top, false);
      f.x = choose_ticks(xr, f.right - f.left, true);
    }
    const double need_left = label_band + kTickLength + kTickGap + f.y.max_label_width;
    double need_right = 18.0;
    if (!f.x.values.empty()) {
      const double last_px = f.map(f.x.values.back(), 0.0).x;
      need_right = std::max(
          need_right, text_width(f.x.labels.back(), kTickFont) / 2.0 + 6.0 - (f.right - last_px));
    }
    if (need_left <= left_margin && need_right <= right_margin) break;
    left_margin = std::max(left_margin, need_left);
    right_margin = std::max(right_margin, need_right);
  }
  return f;
}

// ---------------------------------------------------------------------------------------------
// Drawing.

struct Piece {
  std::vector<Point> points;  // decimated, px
};

struct DrawnSeries {
  std::string color;
  std::vector<Piece> pieces;
  std::vector<Point> dots;     // isolated points
  std::vector<Point> markers;  // when Series::markers
};

/// The series in px: cut `cut_margin_px` outside the data area, split at gaps, decimated.
DrawnSeries trace(const Series& s, const Frame& f, std::string color, double cut_margin_px) {
  DrawnSeries d;
  d.color = std::move(color);
  const double x0 = f.left - cut_margin_px, x1 = f.right + cut_margin_px;
  const double y0 = f.top - cut_margin_px, y1 = f.bottom + cut_margin_px;
  const auto inside = [&](Point p) { return p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1; };
  std::vector<Point> run;  // cut to the window, not yet decimated
  const auto flush = [&] {
    if (run.size() == 1) {
      d.dots.push_back(run.front());
    } else if (run.size() > 1) {
      d.pieces.push_back({decimate(run)});
    }
    run.clear();
  };
  bool have_prev = false;
  Point prev{0.0, 0.0};
  for (std::size_t k = 0; k < s.x.size(); ++k) {
    Point p{0.0, 0.0};
    bool ok = std::isfinite(s.x[k]) && std::isfinite(s.y[k]);
    if (ok) {
      p = f.map(s.x[k], s.y[k]);
      ok = std::isfinite(p.x) && std::isfinite(p.y);
    }
    if (!ok) {
      flush();
      have_prev = false;
      continue;
    }
    if (s.markers && inside(p)) {
      const bool near_last = !d.markers.empty() && std::abs(d.markers.back().x - p.x) < 1.0 &&
                             std::abs(d.markers.back().y - p.y) < 1.0;
      if (!near_last) d.markers.push_back(p);
    }
    if (!have_prev) {
      if (inside(p)) run.push_back(p);
    } else {
      Point a = prev, b = p;
      bool a_cut = false, b_cut = false;
      if (clip_segment(a, b, x0, y0, x1, y1, a_cut, b_cut)) {
        if (a_cut) flush();
        if (run.empty()) run.push_back(a);
        run.push_back(b);
        if (b_cut) flush();
      } else {
        flush();
      }
    }
    prev = p;
    have_prev = true;
  }
  flush();
  return d;
}

void append(std::string& out, std::initializer_list<std::string_view> parts) {
  for (auto p : parts) out += p;
}

/// A path of filled circles of radius r.
std::string circles_path(const std::vector<Point>& pts, double r) {
  std::string d;
  const std::string rs = fmt_px(r), ds = fmt_px(2.0 * r);
  for (const Point& p : pts)
    append(d, {"M", fmt_px(p.x - r), ",", fmt_px(p.y), "a", rs, ",", rs, " 0 1,0 ", ds, ",0a", rs,
               ",", rs, " 0 1,0 -", ds, ",0"});
  return d;
}

std::string dash_array(double width_px) {
  const double k = std::max(1.0, width_px / 1.5);
  return fmt_px(6.0 * k) + " " + fmt_px(4.0 * k);
}

/// How far ink reaches from a data point, px: the dot of an isolated point, a marker.
double dot_radius(const Series& s) {
  return std::max(1.5, s.width_px);
}
double marker_radius(const Series& s) {
  return std::max(2.5, 1.2 * s.width_px);
}

void draw_grid(std::string& out, const Frame& f) {
  append(out, {"<g class=\"grid\" stroke=\"", kGridColor,
               "\" stroke-width=\"1\" shape-rendering=\"crispEdges\">\n"});
  for (double v : f.x.values) {
    const std::string px = fmt_px(f.map(v, 0.0).x);
    append(out, {"<line x1=\"", px, "\" y1=\"", fmt_px(f.top), "\" x2=\"", px, "\" y2=\"",
                 fmt_px(f.bottom), "\"/>\n"});
  }
  for (double v : f.y.values) {
    const std::string py = fmt_px(f.map(0.0, v).y);
    append(out, {"<line x1=\"", fmt_px(f.left), "\" y1=\"", py, "\" x2=\"", fmt_px(f.right),
                 "\" y2=\"", py, "\"/>\n"});
  }
  out += "</g>\n";
}

/// Dashed lines at the reference levels, each labelled with its value; returns their px rows.
std::vector<double> draw_reference_lines(std::string& out, const Frame& f,
                                         const std::vector<double>& levels,
                                         const std::string& clip) {
  std::vector<double> rows;
  if (levels.empty()) return rows;
  const double y_scale = std::pow(10.0, -f.y.exponent);  // as the tick labels show values
  append(out, {"<g class=\"reference\" clip-path=\"url(#", clip, ")\">\n"});
  for (double r : levels) {
    const double py = f.map(0.0, r).y;
    if (py < f.top - 0.5 || py > f.bottom + 0.5) continue;  // outside given limits
    rows.push_back(py);
    append(out, {"<line x1=\"", fmt_px(f.left), "\" y1=\"", fmt_px(py), "\" x2=\"", fmt_px(f.right),
                 "\" y2=\"", fmt_px(py), "\" stroke=\"", kReferenceColor,
                 "\" stroke-width=\"1\" stroke-dasharray=\"5 4\"/>\n"});
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.4g", r * y_scale);
    append(out, {"<text x=\"", fmt_px(f.left + 5.0), "\" y=\"", fmt_px(py - 4.0), "\" font-size=\"",
                 fmt_px(kRefFont), "\" fill=\"", kReferenceColor,
                 "\" stroke=\"white\" stroke-width=\"3\" paint-order=\"stroke\">", escape_html(buf),
                 "</text>\n"});
  }
  out += "</g>\n";
  return rows;
}

void draw_series(std::string& out, const std::vector<Series>& series,
                 const std::vector<DrawnSeries>& drawn, const std::string& clip) {
  append(out, {"<g class=\"data\" clip-path=\"url(#", clip, ")\">\n"});
  for (std::size_t i = 0; i < series.size(); ++i) {
    const Series& s = series[i];
    const DrawnSeries& d = drawn[i];
    const std::string color = escape_html(d.color);
    append(out,
           {"<g class=\"series\" data-index=\"", std::to_string(i), "\" fill=\"none\" stroke=\"",
            color, "\" stroke-width=\"", fmt_px(s.width_px),
            "\" stroke-linejoin=\"round\" stroke-linecap=\"", s.dashed ? "butt" : "round", "\""});
    if (s.dashed) append(out, {" stroke-dasharray=\"", dash_array(s.width_px), "\""});
    out += ">\n";
    for (const Piece& piece : d.pieces) {
      out += "<polyline points=\"";
      for (std::size_t k = 0; k < piece.points.size(); ++k) {
        if (k > 0) out += ' ';
        append(out, {fmt_px(piece.points[k].x), ",", fmt_px(piece.points[k].y)});
      }
      out += "\"/>\n";
    }
    if (!d.dots.empty())
      append(out, {"<path class=\"dots\" stroke=\"none\" fill=\"", color, "\" d=\"",
                   circles_path(d.dots, dot_radius(s)), "\"/>\n"});
    if (!d.markers.empty())
      append(out, {"<path class=\"markers\" stroke=\"none\" fill=\"", color, "\" d=\"",
                   circles_path(d.markers, marker_radius(s)), "\"/>\n"});
    out += "</g>\n";
  }
  out += "</g>\n";
}

void draw_frame_and_tick_labels(std::string& out, const Frame& f) {
  append(out, {"<rect class=\"frame\" x=\"", fmt_px(f.left), "\" y=\"", fmt_px(f.top),
               "\" width=\"", fmt_px(f.right - f.left), "\" height=\"", fmt_px(f.bottom - f.top),
               "\" fill=\"none\" stroke=\"", kFrameColor,
               "\" stroke-width=\"1\" shape-rendering=\"crispEdges\"/>\n"});
  append(out, {"<g class=\"ticks\" stroke=\"", kFrameColor,
               "\" stroke-width=\"1\" shape-rendering=\"crispEdges\">\n"});
  for (double v : f.x.values) {
    const std::string px = fmt_px(f.map(v, 0.0).x);
    append(out, {"<line x1=\"", px, "\" y1=\"", fmt_px(f.bottom), "\" x2=\"", px, "\" y2=\"",
                 fmt_px(f.bottom + kTickLength), "\"/>\n"});
  }
  for (double v : f.y.values) {
    const std::string py = fmt_px(f.map(0.0, v).y);
    append(out, {"<line x1=\"", fmt_px(f.left - kTickLength), "\" y1=\"", py, "\" x2=\"",
                 fmt_px(f.left), "\" y2=\"", py, "\"/>\n"});
  }
  out += "</g>\n";
  append(out, {"<g class=\"tick-labels\" font-size=\"", fmt_px(kTickFont), "\">\n"});
  const double x_baseline = f.bottom + kTickLength + kTickGap + 0.76 * kTickFont;
  for (std::size_t k = 0; k < f.x.values.size(); ++k)
    append(out, {"<text class=\"xtick\" x=\"", fmt_px(f.map(f.x.values[k], 0.0).x), "\" y=\"",
                 fmt_px(x_baseline), "\" text-anchor=\"middle\">", escape_html(f.x.labels[k]),
                 "</text>\n"});
  for (std::size_t k = 0; k < f.y.values.size(); ++k)
    append(out, {"<text class=\"ytick\" x=\"", fmt_px(f.left - kTickLength - kTickGap), "\" y=\"",
                 fmt_px(f.map(0.0, f.y.values[k]).y + 0.36 * kTickFont), "\" text-anchor=\"end\">",
                 escape_html(f.y.labels[k]), "</text>\n"});
  out += "</g>\n";
}

/// Axis labels (with the power of ten the tick labels share) and the title.
void draw_labels(std::string& out, const Frame& f, const PlotOptions& o) {
  const auto axis_text = [](const std::string& label, int exponent) {
    if (exponent == 0) return label;
    return label.empty() ? power_of_ten(exponent) : label + "  [" + power_of_ten(exponent) + "]";
  };
  const std::string x_text = axis_text(o.x_label, f.x.exponent);
  const std::string y_text = axis_text(o.y_label, f.y.exponent);
  const double plot_cx = 0.5 * (f.left + f.right), plot_cy = 0.5 * (f.top + f.bottom);
  if (!x_text.empty()) {
    const double baseline = o.height_px - kPad - 0.24 * kLabelFont;
    append(out, {"<text class=\"xlabel\" x=\"", fmt_px(plot_cx), "\" y=\"", fmt_px(baseline),
                 "\" font-size=\"", fmt_px(kLabelFont), "\" text-anchor=\"middle\">",
                 escape_html(x_text), "</text>\n"});
  }
  if (!y_text.empty()) {
    const double baseline = kPad + 0.76 * kLabelFont;  // rotated: glyphs rise to the left
    append(out, {"<text class=\"ylabel\" x=\"", fmt_px(baseline), "\" y=\"", fmt_px(plot_cy),
                 "\" font-size=\"", fmt_px(kLabelFont),
                 "\" text-anchor=\"middle\" transform=\"rotate(-90 ", fmt_px(baseline), " ",
                 fmt_px(plot_cy), ")\">", escape_html(y_text), "</text>\n"});
  }
  if (!o.title.empty())
    append(out,
           {"<text class=\"title\" x=\"", fmt_px(plot_cx), "\" y=\"",
            fmt_px(kPad + 0.8 * kTitleFont), "\" font-size=\"", fmt_px(kTitleFont),
            "\" font-weight=\"bold\" text-anchor=\"middle\">", escape_html(o.title), "</text>\n"});
}

struct Box {
  double x, y, w, h;  // px
  [[nodiscard]] bool contains(Point p) const {
    return p.x >= x && p.x <= x + w && p.y >= y && p.y <= y + h;
  }
};

/// How much drawn data a box would hide: segments crossing it, dots and markers in it,
/// reference lines through it.
std::size_t data_under(const Box& b, const std::vector<DrawnSeries>& drawn,
                       const std::vector<double>& reference_rows) {
  std::size_t hits = 0;
  for (const DrawnSeries& d : drawn) {
    for (const Piece& piece : d.pieces)
      for (std::size_t k = 1; k < piece.points.size(); ++k)
        hits += segment_hits(piece.points[k - 1], piece.points[k], b.x, b.y, b.x + b.w, b.y + b.h);
    for (const auto* pts : {&d.dots, &d.markers})
      for (const Point& p : *pts) hits += b.contains(p);
  }
  for (double py : reference_rows) hits += py >= b.y && py <= b.y + b.h;
  return hits;
}

/// The legend inside the data area, where it hides the least data.
void draw_legend(std::string& out, const Frame& f, const std::vector<Series>& series,
                 const std::vector<DrawnSeries>& drawn, const std::vector<double>& reference_rows) {
  std::vector<std::size_t> entries;
  for (std::size_t i = 0; i < series.size(); ++i)
    if (!series[i].label.empty()) entries.push_back(i);
  if (entries.empty()) return;
  constexpr double kRow = 18.0, kInner = 7.0, kSample = 26.0, kInset = 8.0;
  double text_w = 0.0;
  for (std::size_t i : entries) text_w = std::max(text_w, text_width(series[i].label, kLegendFont));
  const double w = kInner + kSample + 6.0 + text_w + kInner;
  const double h = 2.0 * kInner + kRow * static_cast<double>(entries.size()) - 4.0;
  // Corners first (top right preferred), then edge middles and the centre, which the data of
  // an XY trajectory often leaves free. Ties go to the earlier place.
  const double x_left = f.left + kInset, x_right = f.right - kInset - w;
  const double x_mid = 0.5 * (f.left + f.right - w);
  const double y_top = f.top + kInset, y_bottom = f.bottom - kInset - h;
  const double y_mid = 0.5 * (f.top + f.bottom - h);
  const std::array<Box, 9> places = {
      Box{x_right, y_top, w, h},   Box{x_left, y_top, w, h}, Box{x_right, y_bottom, w, h},
      Box{x_left, y_bottom, w, h}, Box{x_mid, y_top, w, h},  Box{x_mid, y_bottom, w, h},
      Box{x_right, y_mid, w, h},   Box{x_left, y_mid, w, h}, Box{x_mid, y_mid, w, h}};
  std::size_t best = 0, best_hits = SIZE_MAX;
  for (std::size_t c = 0; c < places.size(); ++c) {
    const std::size_t hits = data_under(places[c], drawn, reference_rows);
    if (hits < best_hits) {
      best_hits = hits;
      best = c;
    }
  }
  const Box& b = places[best];
  append(out, {"<g class=\"legend\" font-size=\"", fmt_px(kLegendFont), "\">\n", "<rect x=\"",
               fmt_px(b.x), "\" y=\"", fmt_px(b.y), "\" width=\"", fmt_px(b.w), "\" height=\"",
               fmt_px(b.h),
               "\" rx=\"3\" fill=\"white\" fill-opacity=\"0.9\" stroke=\"#bbbbbb\" "
               "stroke-width=\"1\"/>\n"});
  for (std::size_t e = 0; e < entries.size(); ++e) {
    const Series& s = series[entries[e]];
    const std::string color = escape_html(drawn[entries[e]].color);
    const double cy = b.y + kInner + 7.0 + kRow * static_cast<double>(e);
    const double sx0 = b.x + kInner, sx1 = sx0 + kSample;
    append(out,
           {"<line x1=\"", fmt_px(sx0), "\" y1=\"", fmt_px(cy), "\" x2=\"", fmt_px(sx1), "\" y2=\"",
            fmt_px(cy), "\" stroke=\"", color, "\" stroke-width=\"", fmt_px(s.width_px), "\""});
    if (s.dashed) append(out, {" stroke-dasharray=\"", dash_array(s.width_px), "\""});
    out += "/>\n";
    if (s.markers)
      append(out, {"<path stroke=\"none\" fill=\"", color, "\" d=\"",
                   circles_path({Point{0.5 * (sx0 + sx1), cy}}, marker_radius(s)), "\"/>\n"});
    append(out, {"<text x=\"", fmt_px(sx1 + 6.0), "\" y=\"", fmt_px(cy + 0.36 * kLegendFont), "\">",
                 escape_html(s.label), "</text>\n"});
  }
  out += "</g>\n";
}

/// The axis ranges: data extent (finite points; with limits given on one axis only the points
/// inside them count for the other, so zooming in on time rescales the values, unless no
/// point is inside) and the reference lines, then the given limits.
void data_ranges(const std::vector<Series>& series, const PlotOptions& o, AxisRange& xr,
                 AxisRange& yr) {
  double x_lo = INFINITY, x_hi = -INFINITY, y_lo = INFINITY, y_hi = -INFINITY;
  double x_lo_all = INFINITY, x_hi_all = -INFINITY, y_lo_all = INFINITY, y_hi_all = -INFINITY;
  for (const Series& s : series) {
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      const double xv = s.x[k], yv = s.y[k];
      if (!std::isfinite(xv) || !std::isfinite(yv)) continue;
      x_lo_all = std::min(x_lo_all, xv);
      x_hi_all = std::max(x_hi_all, xv);
      y_lo_all = std::min(y_lo_all, yv);
      y_hi_all = std::max(y_hi_all, yv);
      if (within(yv, o.y_min, o.y_max)) {
        x_lo = std::min(x_lo, xv);
        x_hi = std::max(x_hi, xv);
      }
      if (within(xv, o.x_min, o.x_max)) {
        y_lo = std::min(y_lo, yv);
        y_hi = std::max(y_hi, yv);
      }
    }
  }
  if (!(x_lo <= x_hi)) {
    x_lo = x_lo_all;
    x_hi = x_hi_all;
  }
  if (!(y_lo <= y_hi)) {
    y_lo = y_lo_all;
    y_hi = y_hi_all;
  }
  for (double r : o.y_reference_lines) {
    y_lo = std::min(y_lo, r);
    y_hi = std::max(y_hi, r);
  }
  xr = resolve_range(x_lo, x_hi, o.x_min, o.x_max, "x");
  yr = resolve_range(y_lo, y_hi, o.y_min, o.y_max, "y");
}

}  // namespace

std::string render_svg_plot(const std::vector<Series>& series, const PlotOptions& options) {
  validate(series, options);
  const PlotOptions& o = options;
  AxisRange xr{}, yr{};
  data_ranges(series, o, xr, yr);
  const Frame f = layout(xr, yr, o);
  const std::string clip = plot_id(series, o) + "-clip";

  double ink = 0.0;  // how far ink reaches from a data point, px
  for (const Series& s : series)
    ink = std::max({ink, dot_radius(s), s.markers ? marker_radius(s) : 0.0});
  std::vector<DrawnSeries> drawn;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const Series& s = series[i];
    std::string color = s.color.empty() ? std::string(kPalette[i % kPalette.size()]) : s.color;
    drawn.push_back(trace(s, f, std::move(color), kCutMargin + ink));
  }

  std::string out;
  out.reserve(16384);
  const std::string w = std::to_string(o.width_px), h = std::to_string(o.height_px);
  append(out, {"<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n",
               "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"", w,
               "\" height=\"", h, "\" viewBox=\"0 0 ", w, " ", h,
               "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\" fill=\"", kTextColor,
               "\">\n"});
  if (!o.title.empty()) append(out, {"<title>", escape_html(o.title), "</title>\n"});

  // The clip region hugs the data area on sides with a given limit; on open sides (which the
  // data cannot pass) it leaves room for the ink of a curve that runs along the edge.
  const double slack = ink + 1.0;
  const double cx0 = f.left - (xr.fixed_lo ? 0.0 : slack);
  const double cx1 = f.right + (xr.fixed_hi ? 0.0 : slack);
  const double cy0 = f.top - (yr.fixed_hi ? 0.0 : slack);
  const double cy1 = f.bottom + (yr.fixed_lo ? 0.0 : slack);
  append(out, {"<defs><clipPath id=\"", clip, "\"><rect x=\"", fmt_px(cx0), "\" y=\"", fmt_px(cy0),
               "\" width=\"", fmt_px(cx1 - cx0), "\" height=\"", fmt_px(cy1 - cy0),
               "\"/></clipPath></defs>\n"});
  append(out, {"<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"});

  draw_grid(out, f);
  const std::vector<double> reference_rows =
      draw_reference_lines(out, f, o.y_reference_lines, clip);
  draw_series(out, series, drawn, clip);
  draw_frame_and_tick_labels(out, f);
  draw_labels(out, f, o);
  if (o.legend) draw_legend(out, f, series, drawn, reference_rows);
  out += "</svg>\n";
  return out;
}

void write_svg_plot(const std::filesystem::path& path, const std::vector<Series>& series,
                    const PlotOptions& options) {
  write_file_atomic(path, render_svg_plot(series, options));
}

}  // namespace quell::io
