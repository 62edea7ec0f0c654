#pragma once
/// Point-to-point moves from a given acceleration pulse or jerk sequence: the toolbox's MDSIZER
/// (MDSIZERA) and MDSIZERJ (report Appendix B).
///
/// A pulse is given sample by sample and held over each sample period (zero-order hold). One pulse
/// takes the axis from rest to a velocity V1; the move is the pulse followed by its negative
/// delayed by nd samples, which brings the axis back to rest after nd T V1 metres. nd is the move
/// distance over nd T V1 rounded up to an integer, and the pulse is scaled down by
/// D / (nd T V1) <= 1 so the move covers D exactly. The pulse's shape is never changed, so a pulse
/// with built-in vibration cancellation keeps it for every distance (for very short moves nd
/// shrinks to 1 and the two pulses overlap). An acceleration pulse of m ones gives a trapezoidal
/// velocity profile, a jerk sequence [1, 0, ..., 0, -1] an S-curve (tests/profiles check both
/// against MoveProfile).

#include <cstddef>
#include <span>
#include <vector>

#include "quell/profiles/vibration.hpp"

namespace quell::profiles {

/// Which derivative of position the pulse samples are.
enum class PulseKind {
  kAcceleration,  ///< MDSIZER: samples in m/s^2
  kJerk,          ///< MDSIZERJ: samples in m/s^3; must sum to 0 (the acceleration returns to 0)
};

/// A move sampled every dt_s from t = 0 (at rest at 0) to its end (at rest at distance_m).
struct SampledMove {
  double dt_s = 0.0;
  PulseKind kind = PulseKind::kAcceleration;
  std::size_t delay_samples = 0;  ///< nd
  double scale = 1.0;             ///< factor applied to the pulse (<= 1)
  /// The held derivative over [k dt, (k+1) dt): scale (p[k] - p[k - nd]), m/s^2 or m/s^3.
  std::vector<double> held;
  /// State at k dt, k = 0 .. held.size() (exact integration of the held samples).
  std::vector<double> position_m, velocity_m_s, acceleration_m_s2;
  [[nodiscard]] double duration_s() const { return dt_s * static_cast<double>(held.size()); }
  /// Its steps (acceleration steps for kAcceleration, jerk steps for kJerk), for
  /// residual_vibration(steps, duration_s(), peak_acceleration(), f, zeta).
  [[nodiscard]] ImpulseDecomposition decompose() const;
  /// Largest |acceleration| at the samples, m/s^2 (its peak: the acceleration is piecewise
  /// constant or linear between samples).
  [[nodiscard]] double peak_acceleration_m_s2() const;
};

/// MDSIZER / MDSIZERJ. distance_m (m) and dt_s (s) finite and > 0; pulse non-empty and finite.
/// Throws std::invalid_argument if a jerk pulse does not sum to 0 (within 1e-12 of its absolute
/// sum) or the pulse does not gain a positive velocity.
SampledMove pulse_move(double distance_m, std::span<const double> pulse, PulseKind kind,
                       double dt_s);

}  // namespace quell::profiles
