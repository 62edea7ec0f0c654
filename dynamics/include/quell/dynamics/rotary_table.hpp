#pragma once
/// The report's negative-shaper experiment on a rotary table (Table 5), as a simulation.
///
/// Model (an assumption; the report gives only the identified mode): the table (inertia J1) and
/// the beam's payload (J2) joined by a torsional spring k and damper c, a PD loop on the table's
/// encoder at 500 Hz (kp = J1 w_c^2, kd = 2 0.7 J1 w_c, w_c = 2 pi loop_frequency_hz), torque
/// on the table. k and c are tuned so that the least-damped closed-loop mode is exactly the
/// identified 2 Hz, zeta = 0.08 (fixed-point iteration on the closed-loop poles). A 1 rad
/// trapezoidal move is shaped outside the loop (as the controller did) with positive ZVD and
/// negative ZV / ZVD / EI (P = 1, V = 5 %) shapers designed for that mode; the payload angle
/// (output x2) is measured. The extra-mass case divides J2 by shift^2 (a 25 % lower frequency
/// for shift = 0.75, with c unchanged) and keeps the shapers. Angles in rad (the chain's "_m"
/// outputs carry rad here), torques in N m, inertias in kg m^2.

#include <optional>
#include <string>
#include <vector>

#include "quell/core/expected.hpp"
#include "quell/dynamics/closed_loop.hpp"
#include "quell/dynamics/state_space.hpp"

namespace quell::dynamics {

struct RotaryTableSetup {
  double mode_frequency_hz = 2.0;  ///< identified closed-loop mode, Hz (report: "near 2 Hz")
  double mode_zeta = 0.08;         ///< its damping (report: "about 0.08")
  double table_inertia = 1.0;      ///< J1, kg m^2
  double payload_inertia = 0.05;   ///< J2, kg m^2
  double servo_rate_hz = 500.0;    ///< report: PD controller at 500 Hz
  double loop_frequency_hz = 8.0;  ///< PD design frequency of the table loop, Hz
  double move_rad = 1.0;           ///< report: a one radian move
  double v_max_rad_s = 10.0;       ///< trapezoid limits (FIG. 41's table: 10 rad/s, 15 rad/s^2)
  double a_max_rad_s2 = 15.0;
  double frequency_shift = 0.75;   ///< extra-mass case: frequency ratio (report: 25 % lower)
  double record_s = 6.0;           ///< simulated time per run, s
  std::size_t fft_samples = 1024;  ///< report: 1024 point FFT
  double peak = 1.0;               ///< negative shapers' peak partial sum P
  double vtol = 0.05;              ///< negative EI's vibration limit V
  void validate(const char* where) const;
};

struct RotaryRow {
  std::string shaper;  ///< "none", "zvd", "negzv", "negzvd", "negei"
  double length_s = 0.0;
  double vibration_pct = 0.0;      ///< FFT magnitude at the mode, % of the unshaped original
  std::optional<double> settle_s;  ///< 2 % settling time (empty: not within the record)
  double vibration_pct_shifted = 0.0;
  std::optional<double> settle_s_shifted;
};

struct RotaryComparison {
  RotaryTableSetup setup;
  double spring_n_m_per_rad = 0.0, damper_n_m_s_per_rad = 0.0;
  PidGains gains;
  ModalPole mode;          ///< the tuned closed-loop mode (what the shapers are designed for)
  ModalPole shifted_mode;  ///< the extra-mass system's mode
  /// The unshaped run's FFT window start (the move's end); a shaped run's window starts its
  /// shaper's length later, where its own command comes to rest.
  double window_start_s = 0.0;
  std::vector<RotaryRow> rows;
};

/// The plant (chain J1 -- k, c -- J2) and loop settings of the rotary table; payload_scale
/// multiplies J2 (1 original, 1 / shift^2 extra mass).
struct RotaryTable {
  StateSpace plant;
  LoopSettings loop;
  ModalPole mode;
  double spring = 0.0, damper = 0.0;
};
RotaryTable rotary_table(const RotaryTableSetup& setup, double payload_scale = 1.0);

/// Runs the comparison (Table 5 form). Throws std::invalid_argument for a bad setup; no solution
/// when a shaper cannot be designed or the tuning does not reach the mode.
Expected<RotaryComparison> rotary_table_comparison(const RotaryTableSetup& setup);

}  // namespace quell::dynamics
