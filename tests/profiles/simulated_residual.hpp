#pragma once
// Residual vibration of a move measured on a simulated mode, independent of profiles/vibration:
// dynamics::AxisSimulator (exact first-order-hold discretisation of x'' + 2 zeta w x' + w^2 x =
// w^2 u) driven by a sampled command, normalised by the initial ringing of one step of the
// move's peak acceleration, derived here in closed form.

#include <cmath>
#include <cstddef>

#include "quell/core/units.hpp"
#include "quell/dynamics/simulate.hpp"
#include "quell/profiles/profile.hpp"

namespace quell_test {

/// Initial ringing amplitude of the step u = a t^2/2 on the spring-only mode. Its particular
/// solution is x_p = a t^2/2 + B t + C with B = -2 zeta a / w, C = a (4 zeta^2 - 1) / w^2; starting
/// at rest, the free part starts at e0 = -C, e0' = -B, of amplitude
/// sqrt(e0^2 + ((e0' + zeta w e0) / w_d)^2).
inline double step_ringing(double a, double frequency_hz, double zeta) {
  const double w = quell::rad_per_s(frequency_hz);
  const double wd = w * std::sqrt(1.0 - zeta * zeta);
  const double e0 = -a * (4.0 * zeta * zeta - 1.0) / (w * w);
  const double de0 = 2.0 * zeta * a / w;
  return std::hypot(e0, (de0 + zeta * w * e0) / wd);
}

/// Runs a spring-only mode (f, zeta) through command(t) sampled at k dt_s for k = 1..n (t_end_s
/// <= n dt_s: the command rests at final_m from t_end_s on) and returns the free ringing about
/// final_m referred back to t_end_s, over step_ringing(a_peak).
template <class Command>
double simulated_residual(Command command, std::size_t n, double t_end_s, double final_m,
                          double a_peak, double frequency_hz, double zeta, double dt_s) {
  using namespace quell::dynamics;
  AxisSimulator sim(AxisModel{{AxisMode{frequency_hz, zeta, 1.0}}, ModeForm::kSpringOnly}, dt_s);
  sim.reset(0.0);
  for (std::size_t k = 1; k <= n; ++k) sim.step(command(k));
  const double w = quell::rad_per_s(frequency_hz);
  const double t_k = static_cast<double>(n) * dt_s;
  const double ringing = sim.modal_amplitudes_m(final_m)[0] * std::exp(zeta * w * (t_k - t_end_s));
  return ringing / step_ringing(a_peak, frequency_hz, zeta);
}

/// Ringing amplitude at the end of the move divided by the initial ringing amplitude of one step
/// of the move's peak acceleration. The first-order-hold sampling error is about (w dt)^2 / 12.
inline double simulated_residual(const quell::profiles::MoveProfile& move, double frequency_hz,
                                 double zeta, double dt_s) {
  const auto n = static_cast<std::size_t>(std::ceil(move.duration_s() / dt_s));
  return simulated_residual(
      [&](std::size_t k) { return move.at(static_cast<double>(k) * dt_s).position_m; }, n,
      move.duration_s(), move.distance_m(), move.peak_acceleration_m_s2(), frequency_hz, zeta,
      dt_s);
}

}  // namespace quell_test
