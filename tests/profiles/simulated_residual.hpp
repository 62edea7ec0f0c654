#pragma once
// Residual vibration of a move measured on a simulated mode, independent of profiles/vibration:
// dynamics::AxisSimulator (exact first-order-hold discretisation of x'' + 2 zeta w x' + w^2 x =
// w^2 u) driven by the move sampled every dt_s, normalised by the initial ringing of one step of
// the move's peak acceleration, derived here in closed form.

#include <cmath>
#include <cstddef>

#include "quell/core/units.hpp"
#include "quell/dynamics/simulate.hpp"
#include "quell/profiles/profile.hpp"

namespace quell_test {

/// Ringing amplitude at the end of the move divided by the initial ringing amplitude of the step
/// u = a t^2/2 (a the peak acceleration). For that step the spring-only mode has the particular
/// solution x_p = a t^2/2 + B t + C with B = -2 zeta a / w, C = a (4 zeta^2 - 1) / w^2; starting at
/// rest, the free part starts at e0 = -C, e0' = -B, of amplitude sqrt(e0^2 + ((e0' + zeta w e0) /
/// w_d)^2). The FOH sampling error is about (w dt)^2 / 12 of the ringing.
inline double simulated_residual(const quell::profiles::MoveProfile& move, double frequency_hz,
                                 double zeta, double dt_s) {
  using namespace quell::dynamics;
  const AxisModel model{{AxisMode{frequency_hz, zeta, 1.0}}, ModeForm::kSpringOnly};
  AxisSimulator sim(model, dt_s);
  sim.reset(0.0);
  const auto n = static_cast<std::size_t>(std::ceil(move.duration_s() / dt_s));
  for (std::size_t k = 1; k <= n; ++k) sim.step(move.at(static_cast<double>(k) * dt_s).position_m);
  const double w = quell::rad_per_s(frequency_hz);
  const double wd = w * std::sqrt(1.0 - zeta * zeta);
  const double t_k = static_cast<double>(n) * dt_s;
  // Refer the free ringing back from the sample time t_k to the end of the move.
  const double ringing =
      sim.modal_amplitudes_m(move.distance_m())[0] * std::exp(zeta * w * (t_k - move.duration_s()));
  const double a = move.peak_acceleration_m_s2();
  const double e0 = -a * (4.0 * zeta * zeta - 1.0) / (w * w);
  const double de0 = 2.0 * zeta * a / w;
  return ringing / std::hypot(e0, (de0 + zeta * w * e0) / wd);
}

}  // namespace quell_test
