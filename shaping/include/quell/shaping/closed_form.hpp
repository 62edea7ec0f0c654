#pragma once
/// Closed-form shapers and the report's published curve fits.
///
/// Every function takes the undamped natural frequency in Hz and the damping ratio,
/// validates them (frequency_hz finite and > 0, 0 <= zeta < 1, 0 < vtol < 1) and returns
/// a unity-gain sequence starting at t = 0. "Exact" forms satisfy their constraints to
/// rounding; "fit" forms are the report's polynomial fits, kept as starting points and
/// cross-checks (their error is measured in tests/shaping/test_closed_form.cpp).

#include <vector>

#include "quell/shaping/impulse_sequence.hpp"

namespace quell::shaping {

/// ZV followed by n derivative constraints (n = 0: ZV, 1: ZVD, 2: ZVDD, 3: ZVDDD).
/// Exact for any damping: amplitudes C(n+1, k) K^k / (1 + K)^(n+1), times k T_d / 2,
/// with K = exp(-zeta pi / sqrt(1 - zeta^2)) (the ZV shaper convolved with itself n times).
ImpulseSequence zv_derivative(double frequency_hz, double zeta, int derivatives);
inline ImpulseSequence zv(double f, double zeta) {
  return zv_derivative(f, zeta, 0);
}
inline ImpulseSequence zvd(double f, double zeta) {
  return zv_derivative(f, zeta, 1);
}
inline ImpulseSequence zvdd(double f, double zeta) {
  return zv_derivative(f, zeta, 2);
}
inline ImpulseSequence zvddd(double f, double zeta) {
  return zv_derivative(f, zeta, 3);
}

/// MZV: three impulses 3/8 of a damped period apart (vectors at 0, 135, 270 degrees),
/// zero vibration at the mode; shorter than ZVD (0.75 T_d), more robust than ZV.
/// Exact for any damping, with the 3/8-period decay K = exp(-0.75 zeta pi / sqrt(1 - zeta^2))
/// (DIGEST §3: firmware that used the half-period decay here is wrong).
ImpulseSequence mzv(double frequency_hz, double zeta);

/// Undamped extra-insensitive shaper, report Eq. 21: [(1+V)/4, (1-V)/2, (1+V)/4] at 0, T/2, T.
ImpulseSequence ei_undamped(double frequency_hz, double vtol);
/// Damped EI surface fit, report Eq. 22 (times in damped periods T_d). A fit, not exact.
ImpulseSequence ei_fit(double frequency_hz, double zeta, double vtol);
/// Undamped two-hump (four-impulse) EI, report Eq. 29 with the corrected
/// x = (V^2 (sqrt(1 - V^2) + 1))^(1/3) (DIGEST §3); times 0, T/2, T, 3T/2.
ImpulseSequence ei2_undamped(double frequency_hz, double vtol);
/// Damped two-hump EI fit for V = 0.05, report Eq. 30, with T_4 = 1.5 T_d (the printed
/// T_4 = T_d is an error, DIGEST §3). A fit, not exact.
ImpulseSequence ei2_fit_v5(double frequency_hz, double zeta);
/// Undamped three-hump (five-impulse) EI; times 0, T/2, T, 3T/2, 2T;
/// A1 = A5 = (1 + 3V + 2 sqrt(2V(V+1)))/16, A2 = A4 = (1-V)/4, A3 = 1 - 2(A1 + A2).
/// Derived in docs/shapers.md from the vibration written as a quadratic in cos(w T/2).
ImpulseSequence ei3_undamped(double frequency_hz, double vtol);
/// Undamped Q-hump EI for any Q >= 1: Q + 2 impulses T/2 apart whose vibration is the
/// equiripple (Dolph-Chebyshev) polynomial V T_d(x): with theta = pi f / (2 f_n),
/// x = a cos(2 theta) + b (Q odd, d = (Q+1)/2) or x = x1 cos(theta) (Q even, d = Q+1), scaled so
/// that the gain is 1 at f = 0 and every hump has height exactly V. Equals ei_undamped,
/// ei2_undamped and ei3_undamped for Q = 1, 2, 3 (tested). Throws for humps outside [1, 40].
ImpulseSequence ei_multi_hump_undamped(double frequency_hz, double vtol, int humps);

/// Frequency ratios (f / f_n) of the zeros and humps of ei_multi_hump_undamped below the
/// modelling frequency, nearest first (those above are 2 - r by symmetry), from the Chebyshev
/// polynomial's roots and extrema; the modelling frequency itself is not listed.
struct HumpFeatures {
  std::vector<double> lower;        ///< ratios below 1, nearest first
  std::vector<bool> lower_is_zero;  ///< whether each is a zero (else a hump)
};
HumpFeatures ei_multi_hump_features(double vtol, int humps);

}  // namespace quell::shaping
