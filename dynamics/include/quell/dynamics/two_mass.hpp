#pragma once
/// The two-mass system of the report's FIG. 25: masses m1 and m2 joined by a spring k (no
/// damper), a force u(t) acting on m1, outputs the positions of both masses. It has a
/// rigid-body mode (the centre of mass, x_c'' = u / (m1 + m2)) and one flexible mode (the
/// stretch q = x1 - x2, q'' + w^2 q = u / m1, w = sqrt(k (m1 + m2) / (m1 m2))), so
///   x1 = x_c + (m2 / M) q,   x2 = x_c - (m1 / M) q,   M = m1 + m2.
/// With a piecewise-constant force each piece is integrated in closed form (a parabola for
/// x_c, a cosine about the static stretch u / (m1 w^2) for q): the simulation is exact to
/// rounding at any output spacing. SI units: kg, N/m, N, m, s.

#include <vector>

namespace quell::dynamics {

struct TwoMassModel {
  double m1_kg = 1.0;      ///< mass the force acts on, kg (> 0)
  double m2_kg = 1.0;      ///< mass at the far end of the spring, kg (> 0)
  double k_n_per_m = 1.0;  ///< spring stiffness, N/m (> 0)

  /// Throws std::invalid_argument naming `where`, the parameter, value, unit and rule.
  void validate(const char* where) const;
  [[nodiscard]] double total_mass_kg() const { return m1_kg + m2_kg; }
  /// Flexible mode, rad/s: sqrt(k (m1 + m2) / (m1 m2)).
  [[nodiscard]] double flexible_omega_rad_s() const;
  /// Flexible mode, Hz.
  [[nodiscard]] double flexible_frequency_hz() const;
  /// Amplitude of the stretch x1 - x2 that a force step of force_n leaves ringing when applied
  /// at rest: |force_n| / (m1 w^2), m. Residual vibration is measured against this.
  [[nodiscard]] double step_vibration_m(double force_n) const;
};

/// Positions (m) and velocities (m/s) of both masses.
struct TwoMassState {
  double x1_m = 0.0, v1_m_s = 0.0;
  double x2_m = 0.0, v2_m_s = 0.0;
};

/// From time_s on, the force on m1 is force_n (until the next switch).
struct ForceSwitch {
  double time_s = 0.0;
  double force_n = 0.0;
};

/// The state after `duration_s` (>= 0) under the constant force `force_n`, in closed form.
TwoMassState advance(const TwoMassModel& model, const TwoMassState& state, double force_n,
                     double duration_s);

/// Amplitude (m) of the stretch x1 - x2 oscillating about its static value under the constant
/// force `force_n`: sqrt((q - u / (m1 w^2))^2 + (q' / w)^2).
double stretch_amplitude_m(const TwoMassModel& model, const TwoMassState& state, double force_n);

/// A force history: zero before the first switch, then each switch's value. Throws
/// std::invalid_argument unless the times are finite, >= 0 and non-decreasing and the forces
/// finite.
struct ForceHistory {
  std::vector<ForceSwitch> switches;
  void validate(const char* where) const;
  /// The force at time t_s (the last switch at or before t_s; 0 before the first).
  [[nodiscard]] double at(double t_s) const;
};

/// The state at t_end_s (>= 0), starting from `initial` at t = 0 under the history; exact.
TwoMassState simulate_to(const TwoMassModel& model, const ForceHistory& force, double t_end_s,
                         const TwoMassState& initial = {});

/// A sampled response: every sample is computed exactly (from the last switch before it).
struct TwoMassResponse {
  std::vector<double> t_s, force_n, x1_m, x2_m, v1_m_s, v2_m_s;
};

/// Samples the response at t = 0, dt_s, 2 dt_s, ... up to t_end_s (inclusive, the last sample
/// exactly at t_end_s). Throws std::invalid_argument for dt_s <= 0, t_end_s < 0 or more than
/// 10^7 samples.
TwoMassResponse simulate_two_mass(const TwoMassModel& model, const ForceHistory& force,
                                  double t_end_s, double dt_s, const TwoMassState& initial = {});

}  // namespace quell::dynamics
