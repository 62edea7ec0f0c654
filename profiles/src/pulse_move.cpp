#include "quell/profiles/pulse_move.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "quell/core/validate.hpp"

namespace quell::profiles {

namespace {

/// Exact integration of one held sample: derivative `d` (acceleration or jerk) over dt.
void advance(PulseKind kind, double d, double dt, double& x, double& v, double& a) {
  if (kind == PulseKind::kAcceleration) {
    x += dt * (v + 0.5 * d * dt);
    v += d * dt;
    a = d;
  } else {
    x += dt * (v + dt * (0.5 * a + d * dt / 6.0));
    v += dt * (a + 0.5 * d * dt);
    a += d * dt;
  }
}

}  // namespace

SampledMove pulse_move(double distance_m, std::span<const double> pulse, PulseKind kind,
                       double dt_s) {
  constexpr const char* kWhere = "profiles::pulse_move";
  require_positive(kWhere, "distance_m", distance_m, "m");
  require_positive(kWhere, "dt_s", dt_s, "s");
  if (pulse.empty()) fail_input(kWhere, "pulse is empty");
  double sum = 0.0, abs_sum = 0.0;
  for (std::size_t k = 0; k < pulse.size(); ++k) {
    require_finite(kWhere, "pulse[" + std::to_string(k) + "]", pulse[k]);
    sum += pulse[k];
    abs_sum += std::abs(pulse[k]);
  }
  if (kind == PulseKind::kJerk && !(std::abs(sum) <= 1e-12 * abs_sum))
    fail_input(kWhere,
               "a jerk pulse must sum to 0 so that the acceleration returns to 0; it sums "
               "to " +
                   format_number(sum));
  // Velocity gained by one pulse, m/s.
  double x = 0.0, v = 0.0, a = 0.0;
  for (double p : pulse) advance(kind, p, dt_s, x, v, a);
  if (kind == PulseKind::kJerk) a = 0.0;  // it is 0 up to rounding
  if (!(v > 0.0))
    fail_input(kWhere, "the pulse gains a velocity of " + format_number(v) +
                           " m/s per unit; it must be > 0 to move forward");
  SampledMove m;
  m.dt_s = dt_s;
  m.kind = kind;
  const double ratio = distance_m / (dt_s * v);  // nd before rounding
  m.delay_samples =
      static_cast<std::size_t>(std::max(1.0, std::ceil(ratio - 1e-12 * std::max(1.0, ratio))));
  m.scale = distance_m / (static_cast<double>(m.delay_samples) * dt_s * v);
  const std::size_t n = pulse.size() + m.delay_samples;
  m.held.assign(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const double now = k < pulse.size() ? pulse[k] : 0.0;
    const double delayed = k >= m.delay_samples && k - m.delay_samples < pulse.size()
                               ? pulse[k - m.delay_samples]
                               : 0.0;
    m.held[k] = m.scale * (now - delayed);
  }
  x = v = a = 0.0;
  m.position_m.push_back(x);
  m.velocity_m_s.push_back(v);
  m.acceleration_m_s2.push_back(a);
  for (double d : m.held) {
    advance(kind, d, dt_s, x, v, a);
    m.position_m.push_back(x);
    m.velocity_m_s.push_back(v);
    m.acceleration_m_s2.push_back(a);
  }
  return m;
}

ImpulseDecomposition SampledMove::decompose() const {
  ImpulseDecomposition d;
  auto& steps = kind == PulseKind::kAcceleration ? d.acceleration_steps : d.jerk_steps;
  double before = 0.0;
  for (std::size_t k = 0; k <= held.size(); ++k) {
    const double now = k < held.size() ? held[k] : 0.0;
    if (now != before) steps.push_back({dt_s * static_cast<double>(k), now - before});
    before = now;
  }
  return d;
}

double SampledMove::peak_acceleration_m_s2() const {
  double peak = 0.0;
  for (double a : acceleration_m_s2) peak = std::max(peak, std::abs(a));
  return peak;
}

}  // namespace quell::profiles
