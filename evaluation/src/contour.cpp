#include "quell/evaluation/contour.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Dense>

#include "quell/core/validate.hpp"
#include "scoring.hpp"

namespace quell::evaluation {

using detail::circle_stats;
using detail::CircleFit;
using detail::fit_circle;
using detail::radius_range;
using detail::Trace;

namespace {

void check_xy(const char* where, const Trajectory& response) {
  response.validate(where, "response");
  if (response.axis_count() < 2)
    fail_input(where, "response has " + std::to_string(response.axis_count()) +
                          " axes; contour error needs x and y");
}

Trace trace_of(const Trajectory& response, const Window& window) {
  const auto [first, last] = window_range(response, window);
  return {response.axes[0].data() + first, response.axes[1].data() + first, last - first};
}

CircleStats circle_of(const char* where, const Trajectory& response,
                      const geometry::Point& nominal_center, double nominal_radius_m,
                      const Window& window) {
  check_xy(where, response);
  require_positive(where, "nominal_radius_m", nominal_radius_m, "m");
  require_finite(where, "nominal_center.x", nominal_center.x(), "m");
  require_finite(where, "nominal_center.y", nominal_center.y(), "m");
  const Trace t = trace_of(response, window);
  if (t.n < 3) fail_input(where, "fewer than 3 response samples inside the window");
  const detail::CirclePass pass =
      detail::circle_pass(t, nominal_center.x(), nominal_center.y(), nominal_radius_m, nullptr);
  return circle_stats(std::span<const Trace>(&t, 1), nominal_center, nominal_radius_m, pass);
}

}  // namespace

std::pair<std::size_t, std::size_t> window_range(const Trajectory& response, const Window& w) {
  const std::size_t n = response.size();
  if (n == 0) return {0, 0};
  // Estimate from the grid, then settle on the exact inclusive test.
  auto index_near = [&](double t) -> std::size_t {
    if (!(t > response.t0_s)) return 0;
    const double k = (t - response.t0_s) / response.dt_s;
    if (!(k < static_cast<double>(n))) return n;
    return static_cast<std::size_t>(k);
  };
  std::size_t first = index_near(w.start_s);
  while (first > 0 && response.time_s(first - 1) >= w.start_s) --first;
  while (first < n && response.time_s(first) < w.start_s) ++first;
  std::size_t last = std::max(first, index_near(w.end_s));
  while (last > first && response.time_s(last - 1) > w.end_s) --last;
  while (last < n && response.time_s(last) <= w.end_s) ++last;
  return {first, last};
}

std::vector<double> contour_errors(const Trajectory& response, const geometry::Path& path,
                                   const Window& window) {
  std::vector<double> out;
  if (path.segments().size() > kIndexedSegments) {
    check_xy("evaluation::contour_errors", response);
    return contour_errors(response, geometry::PathIndex(path), window);
  }
  contour_errors_into(response, path, window, out);
  return out;
}

std::vector<double> contour_errors(const Trajectory& response, const geometry::PathIndex& index,
                                   const Window& window) {
  constexpr const char* kWhere = "evaluation::contour_errors";
  check_xy(kWhere, response);
  const auto [first, last] = window_range(response, window);
  if (first == last) fail_input(kWhere, "no response sample lies inside the window");
  std::vector<double> out(last - first);
  const double* x = response.axes[0].data();
  const double* y = response.axes[1].data();
  std::size_t hint = 0;
  for (std::size_t k = first; k < last; ++k) {
    // The nearest distance, the same value Path::distance gives (both take the minimum of the
    // segments' exact distances).
    const geometry::PathProjection p = index.closest(geometry::Point(x[k], y[k]), hint);
    out[k - first] = p.distance_m;
    hint = p.segment;
  }
  return out;
}

void contour_errors_into(const Trajectory& response, const geometry::Path& path,
                         const Window& window, std::vector<double>& out) {
  constexpr const char* kWhere = "evaluation::contour_errors";
  check_xy(kWhere, response);
  const auto [first, last] = window_range(response, window);
  if (first == last) fail_input(kWhere, "no response sample lies inside the window");
  out.resize(last - first);
  const double* x = response.axes[0].data();
  const double* y = response.axes[1].data();
  for (std::size_t k = first; k < last; ++k)
    out[k - first] = path.distance(geometry::Point(x[k], y[k]));
}

ContourStats summarize(std::vector<double> errors) {
  if (errors.empty()) fail_input("evaluation::summarize", "errors is empty");
  return summarize_in_place(errors);
}

ContourStats summarize_in_place(std::span<double> errors) {
  if (errors.empty()) fail_input("evaluation::summarize", "errors is empty");
  ContourStats s;
  s.samples = errors.size();
  double sum = 0.0, sum2 = 0.0;
  for (double e : errors) {
    s.max_m = std::max(s.max_m, e);
    sum += e;
    sum2 += e * e;
  }
  const auto n = static_cast<double>(errors.size());
  s.mean_m = sum / n;
  s.rms_m = std::sqrt(sum2 / n);
  const auto rank = static_cast<std::size_t>(std::ceil(0.99 * n));
  const std::size_t idx = rank == 0 ? 0 : rank - 1;
  std::nth_element(errors.begin(), errors.begin() + static_cast<std::ptrdiff_t>(idx), errors.end());
  s.p99_m = errors[idx];
  return s;
}

ContourStats contour_error(const Trajectory& response, const geometry::Path& path,
                           const Window& window) {
  std::vector<double> errors = contour_errors(response, path, window);
  return summarize_in_place(errors);
}

CircleStats circle_metrics(const Trajectory& response, const geometry::Point& nominal_center,
                           double nominal_radius_m, const Window& window) {
  return circle_of("evaluation::circle_metrics", response, nominal_center, nominal_radius_m,
                   window);
}

BidirectionalCircleStats bidirectional_circle_metrics(const Trajectory& ccw,
                                                      const Window& ccw_window,
                                                      const Trajectory& cw, const Window& cw_window,
                                                      const geometry::Point& nominal_center,
                                                      double nominal_radius_m) {
  constexpr const char* kWhere = "evaluation::bidirectional_circle_metrics";
  BidirectionalCircleStats b;
  b.ccw = circle_of(kWhere, ccw, nominal_center, nominal_radius_m, ccw_window);
  b.cw = circle_of(kWhere, cw, nominal_center, nominal_radius_m, cw_window);
  const Trace both[2] = {trace_of(ccw, ccw_window), trace_of(cw, cw_window)};
  detail::KasaSums kasa = detail::circle_pass(both[0], nominal_center.x(), nominal_center.y(),
                                              nominal_radius_m, nullptr)
                              .kasa;
  kasa.add(detail::circle_pass(both[1], nominal_center.x(), nominal_center.y(), nominal_radius_m,
                               nullptr)
               .kasa);
  const CircleFit fit = fit_circle(both, nominal_center.x(), nominal_center.y(), kasa);
  b.lsq_center_x_m = nominal_center.x() + fit.cx;
  b.lsq_center_y_m = nominal_center.y() + fit.cy;
  b.lsq_radius_m = fit.r;
  const auto [lo, hi] = radius_range(both, b.lsq_center_x_m, b.lsq_center_y_m);
  b.circular_deviation_m = hi - lo;
  b.mean_radial_deviation_m = fit.r - nominal_radius_m;
  return b;
}

ResidualStats residual_after(const Trajectory& response, const Trajectory& command, double rest_s) {
  constexpr const char* kWhere = "evaluation::residual_after";
  response.validate(kWhere, "response");
  command.validate(kWhere, "command");
  require_finite(kWhere, "rest_s", rest_s, "s");
  if (response.axis_count() != command.axis_count() || response.size() != command.size())
    fail_input(kWhere, "response and command must have the same axes and samples");
  if (response.t0_s != command.t0_s || response.dt_s != command.dt_s)
    fail_input(kWhere, "response (t0_s = " + format_number(response.t0_s) +
                           " s, dt_s = " + format_number(response.dt_s) +
                           " s) and command (t0_s = " + format_number(command.t0_s) +
                           " s, dt_s = " + format_number(command.dt_s) +
                           " s) must share one time grid");
  ResidualStats s = detail::residual_unchecked(response, command, rest_s);
  if (s.per_axis_max_m.empty())
    fail_input(kWhere, "no sample at or after rest_s = " + format_number(rest_s) + " s");
  return s;
}

ResidualStats detail::residual_unchecked(const Trajectory& response, const Trajectory& command,
                                         double rest_s) {
  ResidualStats s;
  s.rest_s = rest_s;
  s.per_axis_max_m.assign(response.axis_count(), 0.0);
  const std::size_t n = response.size();
  const auto [first, last] = window_range(response, Window{rest_s, INFINITY});
  const bool any = first < last;
  if (response.axis_count() == 2) {
    const double* x = response.axes[0].data();
    const double* y = response.axes[1].data();
    const double ex = command.axes[0].back(), ey = command.axes[1].back();
    double mx = 0.0, my = 0.0, m2 = 0.0;
#pragma omp simd reduction(max : mx, my, m2)
    for (std::size_t k = first; k < n; ++k) {
      const double dx = x[k] - ex, dy = y[k] - ey;
      mx = std::max(mx, std::abs(dx));
      my = std::max(my, std::abs(dy));
      m2 = std::max(m2, dx * dx + dy * dy);
    }
    s.per_axis_max_m = {mx, my};
    s.max_m = std::sqrt(m2);
  } else {
    for (std::size_t k = first; k < n; ++k) {
      double d2 = 0.0;
      for (std::size_t a = 0; a < response.axis_count(); ++a) {
        const double e = response.axes[a][k] - command.axes[a].back();
        s.per_axis_max_m[a] = std::max(s.per_axis_max_m[a], std::abs(e));
        d2 += e * e;
      }
      s.max_m = std::max(s.max_m, std::sqrt(d2));
    }
  }
  if (!any) s.per_axis_max_m.clear();  // the caller reports it
  return s;
}

}  // namespace quell::evaluation
