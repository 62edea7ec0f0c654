#include "quell/evaluation/contour.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Dense>

#include "quell/core/validate.hpp"

namespace quell::evaluation {

namespace {

void check_xy(const char* where, const Trajectory& response) {
  response.validate(where, "response");
  if (response.axis_count() < 2)
    fail_input(where, "response has " + std::to_string(response.axis_count()) +
                          " axes; contour error needs x and y");
}

bool in_window(const Window& w, double t) {
  return t >= w.start_s && t <= w.end_s;
}

}  // namespace

std::vector<double> contour_errors(const Trajectory& response, const geometry::Path& path,
                                   const Window& window) {
  constexpr const char* kWhere = "evaluation::contour_errors";
  check_xy(kWhere, response);
  std::vector<double> out;
  out.reserve(response.size());
  const auto& x = response.axes[0];
  const auto& y = response.axes[1];
  for (std::size_t k = 0; k < response.size(); ++k) {
    if (!in_window(window, response.time_s(k))) continue;
    out.push_back(path.closest(geometry::Point(x[k], y[k])).distance_m);
  }
  if (out.empty()) fail_input(kWhere, "no response sample lies inside the window");
  return out;
}

ContourStats summarize(std::vector<double> errors) {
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
  return summarize(contour_errors(response, path, window));
}

CircleStats circle_metrics(const Trajectory& response, const geometry::Point& nominal_center,
                           double nominal_radius_m, const Window& window) {
  constexpr const char* kWhere = "evaluation::circle_metrics";
  check_xy(kWhere, response);
  require_positive(kWhere, "nominal_radius_m", nominal_radius_m, "m");
  require_finite(kWhere, "nominal_center.x", nominal_center.x(), "m");
  require_finite(kWhere, "nominal_center.y", nominal_center.y(), "m");
  std::vector<Eigen::Vector2d> pts;
  for (std::size_t k = 0; k < response.size(); ++k)
    if (in_window(window, response.time_s(k)))
      pts.emplace_back(response.axes[0][k], response.axes[1][k]);
  if (pts.size() < 3) fail_input(kWhere, "fewer than 3 response samples inside the window");

  CircleStats s;
  s.nominal_radius_m = nominal_radius_m;
  s.r_min_m = std::numeric_limits<double>::infinity();
  for (const auto& p : pts) {
    const double r = (p - nominal_center).norm();
    s.r_min_m = std::min(s.r_min_m, r);
    s.r_max_m = std::max(s.r_max_m, r);
    s.max_radius_deviation_m = std::max(s.max_radius_deviation_m, std::abs(r - nominal_radius_m));
  }
  s.radius_envelope_m = s.r_max_m - s.r_min_m;

  // Least-squares circle: algebraic (Kasa) fit, refined by Gauss-Newton on the geometric
  // residuals |p - c| - R. Coordinates are taken relative to the nominal centre.
  const auto n = static_cast<Eigen::Index>(pts.size());
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d p = pts[static_cast<std::size_t>(i)] - nominal_center;
    a(i, 0) = p.x();
    a(i, 1) = p.y();
    a(i, 2) = 1.0;
    b(i) = p.squaredNorm();
  }
  const Eigen::Vector3d k = a.colPivHouseholderQr().solve(b);
  Eigen::Vector2d c(0.5 * k(0), 0.5 * k(1));
  double radius = std::sqrt(std::max(0.0, k(2) + c.squaredNorm()));
  for (int it = 0; it < 20; ++it) {
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    for (const auto& q : pts) {
      const Eigen::Vector2d d = q - nominal_center - c;
      const double dist = d.norm();
      if (dist == 0.0) continue;
      const Eigen::Vector3d j(-d.x() / dist, -d.y() / dist, -1.0);
      const double r = dist - radius;
      jtj += j * j.transpose();
      jtr += j * r;
    }
    const Eigen::Vector3d step = jtj.ldlt().solve(-jtr);
    if (!step.allFinite()) break;
    c += step.head<2>();
    radius += step(2);
    if (step.norm() < 1e-15 * (1.0 + radius)) break;
  }
  s.lsq_center_x_m = nominal_center.x() + c.x();
  s.lsq_center_y_m = nominal_center.y() + c.y();
  s.lsq_radius_m = radius;
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const auto& q : pts) {
    const double r = (q - nominal_center - c).norm();
    lo = std::min(lo, r);
    hi = std::max(hi, r);
  }
  s.circular_deviation_m = hi - lo;
  return s;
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
  ResidualStats s;
  s.rest_s = rest_s;
  s.per_axis_max_m.assign(response.axis_count(), 0.0);
  bool any = false;
  for (std::size_t k = 0; k < response.size(); ++k) {
    if (response.time_s(k) < rest_s) continue;
    any = true;
    double d2 = 0.0;
    for (std::size_t a = 0; a < response.axis_count(); ++a) {
      const double e = response.axes[a][k] - command.axes[a].back();
      s.per_axis_max_m[a] = std::max(s.per_axis_max_m[a], std::abs(e));
      d2 += e * e;
    }
    s.max_m = std::max(s.max_m, std::sqrt(d2));
  }
  if (!any) fail_input(kWhere, "no sample at or after rest_s = " + format_number(rest_s) + " s");
  return s;
}

}  // namespace quell::evaluation
