#pragma once
/// Units and frequency conversions. Quell is SI throughout; frequencies enter and
/// leave in Hz (`frequency_hz`, the undamped natural frequency) and are converted once.

#include <cmath>
#include <numbers>

namespace quell {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// Angular frequency in rad/s of a frequency in Hz.
constexpr double rad_per_s(double frequency_hz) {
  return kTwoPi * frequency_hz;
}

/// Damped natural frequency f_d = f_n sqrt(1 - zeta^2), Hz.
inline double damped_frequency_hz(double frequency_hz, double zeta) {
  return frequency_hz * std::sqrt(1.0 - zeta * zeta);
}
/// Undamped natural frequency from a damped (ringing) one, Hz.
inline double undamped_frequency_hz(double damped_frequency_hz, double zeta) {
  return damped_frequency_hz / std::sqrt(1.0 - zeta * zeta);
}
/// Damped period T_d = 1 / f_d, s.
inline double damped_period_s(double frequency_hz, double zeta) {
  return 1.0 / damped_frequency_hz(frequency_hz, zeta);
}

inline constexpr double kMillimetre = 1e-3;  ///< metres per millimetre

}  // namespace quell
