#include "quell/profiles/torque_speed.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "quell/core/validate.hpp"
#include "quell/shaping/apply.hpp"

namespace quell::profiles {

namespace {

constexpr const char* kWhere = "profiles::TorqueLimitedMove";

/// expm1(y) / y, and (exp(y) - 1 - y) / y^2, without cancellation near y = 0.
double phi1(double y) {
  return std::abs(y) < 1e-5 ? 1.0 + y * (0.5 + y / 6.0) : std::expm1(y) / y;
}
double phi2(double y) {
  return std::abs(y) < 1e-3
             ? 0.5 + y * (1.0 / 6.0 + y * (1.0 / 24.0 + y * (1.0 / 120.0 + y / 720.0)))
             : (std::expm1(y) - y) / (y * y);
}
/// log1p(x) / x near x = 0.
double log_ratio(double x) {
  return std::abs(x) < 1e-5 ? 1.0 - x * (0.5 - x / 3.0) : std::log1p(x) / x;
}

}  // namespace

TorqueLimitedMove::TorqueLimitedMove(double distance_rad, const TorqueSpeedCurve& curve,
                                     double inertia_kg_m2, double w_max_rad_s)
    : distance_(distance_rad) {
  require_positive(kWhere, "distance_rad", distance_rad, "rad");
  require_positive(kWhere, "inertia_kg_m2", inertia_kg_m2, "kg m^2");
  require_positive(kWhere, "w_max_rad_s", w_max_rad_s, "rad/s");
  const auto& w = curve.speed_rad_s;
  const auto& tq = curve.torque_n_m;
  if (w.size() < 2 || w.size() != tq.size())
    fail_input(kWhere, "the curve needs at least 2 points and as many torques as speeds (" +
                           std::to_string(w.size()) + " speeds, " + std::to_string(tq.size()) +
                           " torques)");
  if (w[0] != 0.0) fail_input(kWhere, "speed_rad_s[0] = " + format_number(w[0]) + " must be 0");
  for (std::size_t i = 0; i < w.size(); ++i) {
    const std::string si = std::to_string(i);
    require_finite(kWhere, "speed_rad_s[" + si + "]", w[i], "rad/s");
    require_positive(kWhere, "torque_n_m[" + si + "]", tq[i], "N m");
    if (i > 0 && !(w[i] > w[i - 1]))
      fail_input(kWhere, "speed_rad_s[" + si + "] = " + format_number(w[i]) +
                             " rad/s must be > speed_rad_s[" + std::to_string(i - 1) +
                             "] = " + format_number(w[i - 1]) + " rad/s");
    if (i > 0 && tq[i] > tq[i - 1])
      fail_input(kWhere, "torque_n_m[" + si + "] = " + format_number(tq[i]) +
                             " N m rises above torque_n_m[" + std::to_string(i - 1) +
                             "] = " + format_number(tq[i - 1]) +
                             " N m; a pull-out curve must not increase with speed");
  }
  if (w_max_rad_s > w.back())
    fail_input(kWhere, "w_max_rad_s = " + format_number(w_max_rad_s) +
                           " rad/s is beyond the curve's last speed " + format_number(w.back()) +
                           " rad/s");
  // The pieces up to w_max, the last one ending exactly there. On a piece the acceleration is
  // linear in speed, a = a0 + slope (w - w0), so dw/dt = a gives w - w0 = a0 t phi1(slope t) and
  // the time to cross a piece of width dw is dw / a0 * log1p(x) / x, x = slope dw / a0.
  double t = 0.0, x = 0.0;
  for (std::size_t i = 0; i + 1 < w.size() && w[i] < w_max_rad_s; ++i) {
    const double a0 = tq[i] / inertia_kg_m2;
    const double slope = (tq[i + 1] - tq[i]) / inertia_kg_m2 / (w[i + 1] - w[i]);
    pieces_.push_back({w[i], a0, slope, t, x});
    const double dw = std::min(w[i + 1], w_max_rad_s) - w[i];
    const double tau = dw / a0 * log_ratio(slope * dw / a0);
    x += w[i] * tau + a0 * tau * tau * phi2(slope * tau);
    t += tau;
  }
  t_accel_ = t;
  x_accel_ = x;
  if (2.0 * x_accel_ <= distance_) {
    w_peak_ = w_max_rad_s;
    t_cruise_ = (distance_ - 2.0 * x_accel_) / w_max_rad_s;
  } else {  // too short: accelerate until half the distance (bisection in time; x grows with t)
    double lo = 0.0, hi = t_accel_;
    for (int it = 0; it < 200 && hi - lo > 1e-15 * t_accel_; ++it) {
      const double mid = 0.5 * (lo + hi);
      double wm = 0.0, xm = 0.0;
      accelerate_for(mid, wm, xm);
      (xm < 0.5 * distance_ ? lo : hi) = mid;
    }
    t_accel_ = 0.5 * (lo + hi);
    accelerate_for(t_accel_, w_peak_, x_accel_);
    x_accel_ = 0.5 * distance_;
    t_cruise_ = 0.0;
  }
}

void TorqueLimitedMove::accelerate_for(double t_s, double& w_rad_s, double& x_rad) const {
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), t_s,
                             [](double t, const Piece& p) { return t < p.t0; });
  const Piece& p = *(it - 1);
  const double tau = t_s - p.t0;
  w_rad_s = p.w0 + p.a0 * tau * phi1(p.slope * tau);
  x_rad = p.x0 + p.w0 * tau + p.a0 * tau * tau * phi2(p.slope * tau);
}

void TorqueLimitedMove::at(double t_s, double& position_rad, double& speed_rad_s) const {
  if (std::isnan(t_s)) fail_input("profiles::TorqueLimitedMove::at", "t_s = nan s must not be NaN");
  const double big_t = duration_s();
  if (t_s <= 0.0 || t_s >= big_t) {
    position_rad = t_s <= 0.0 ? 0.0 : distance_;
    speed_rad_s = 0.0;
    return;
  }
  if (t_s <= t_accel_) {
    accelerate_for(t_s, speed_rad_s, position_rad);
  } else if (t_s <= t_accel_ + t_cruise_) {
    position_rad = x_accel_ + w_peak_ * (t_s - t_accel_);
    speed_rad_s = w_peak_;
  } else {
    double x = 0.0;
    accelerate_for(big_t - t_s, speed_rad_s, x);
    position_rad = distance_ - x;
  }
}

Signal TorqueLimitedMove::sample(double dt_s) const {
  require_positive("profiles::TorqueLimitedMove::sample", "dt_s", dt_s, "s");
  const auto n = static_cast<std::size_t>(std::ceil(duration_s() / dt_s)) + 1;
  Signal s{0.0, dt_s, std::vector<double>(n)};
  for (std::size_t k = 0; k < n; ++k) {
    double w = 0.0;
    at(static_cast<double>(k) * dt_s, s.values[k], w);
  }
  return s;
}

Signal shaped_samples(const TorqueLimitedMove& move, const shaping::ImpulseSequence& shaper,
                      double dt_s) {
  return shaping::apply(shaper, move.sample(dt_s));
}

}  // namespace quell::profiles
