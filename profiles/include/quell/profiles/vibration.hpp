#pragma once
/// Residual vibration of trapezoidal, S-curve and parabolic moves, computed from their impulse
/// decomposition (report CR-189439, "Tuning Trapezoidal, S-Curve, and Parabolic Profiles",
/// Eqs. 5-6 and 17-19), and sensitivity curves (FIGS. 70, 71, 74).
///
/// A move's acceleration is piecewise linear, so it is a sum of steps in acceleration (where it
/// jumps) and steps in jerk (where its slope changes). The report views the trapezoid as a unit
/// acceleration step convolved with two two-impulse shapers [0, t1; sqrt(a), -sqrt(a)] and
/// [0, t2; sqrt(a), -sqrt(a)], the S-curve as a jerk step convolved with three, and the parabolic
/// profile as the sum of two four-impulse sequences. decompose() reads the steps from the move's
/// constant-jerk segments, which is the same thing expanded (tests/profiles check the products).
///
/// The steps of a rest-to-rest move sum to zero, so they are not an ImpulseSequence (whose gain
/// must be non-zero); their vibration comes from shaping::vibration_vector, the sum behind
/// shaping::residual_vibration.

#include <cstddef>
#include <vector>

#include "quell/profiles/profile.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/impulse_sequence.hpp"

namespace quell::profiles {

/// A move as steps: acceleration a(t) = sum A_i H(t - t_i) + sum J_k (t - t_k) H(t - t_k).
struct ImpulseDecomposition {
  /// Jumps of the acceleration: time s, amplitude m/s^2 (trapezoid and parabolic).
  std::vector<shaping::Impulse> acceleration_steps;
  /// Changes of the jerk: time s, amplitude m/s^3 (S-curve and parabolic).
  std::vector<shaping::Impulse> jerk_steps;
};

/// The steps of a move, in time order, read from its segments (steps of zero size left out).
ImpulseDecomposition decompose(const MoveProfile& move);

/// Residual vibration of a mode of undamped natural frequency frequency_hz (Hz, > 0) and damping
/// zeta ([0, 1)) after the move, as a fraction of the vibration a single step of the move's peak
/// acceleration leaves (the report's normalisation, DIGEST §2: the ringing at the end of the move
/// relative to the initial ringing of that step). For a mode x'' + 2 zeta w x' + w^2 x = G(u)
/// with poles p, p* (p = -zeta w + i w_d) a step of size A at t_i rings with a complex amplitude
/// proportional to A exp(-p t_i) and a jerk step of size J with J exp(-p t_i) / p, so
///   V = |sum_acc A_i e^{-p* t_i} + sum_jerk J_k e^{-p* t_k} / p*| e^{-zeta w t_end} / a_peak,
/// independent of the mode's numerator (spring only or spring and damper). Undamped, this is the
/// metrics' rule: zero when the report's metrics are integers (profile.hpp). Throws
/// std::invalid_argument for a bad frequency or damping.
///
/// Accuracy: absolute rounding error about 8 eps (1 + j / (w a_peak)) (1 + w t_end), eps = 1.1e-16:
/// the jerk steps of size j / w nearly cancel when the jerk phases are far shorter than a period,
/// and phases w t lose digits over many periods (docs/profiles.md gives the measured floor).
double residual_vibration(const MoveProfile& move, double frequency_hz, double zeta);

/// The move convolved with a shaper (report procedure 7: a tuned profile combined with a shaper
/// for the system's frequency and damping): every step of the move repeated at each impulse,
/// scaled by its amplitude (step by step, impulse by impulse; equal times are not merged).
ImpulseDecomposition decompose(const MoveProfile& move, const shaping::ImpulseSequence& shaper);

/// Residual vibration of the shaped move (the move convolved with `shaper`) after it ends
/// (duration + the shaper's last time), as a fraction of one step of the unshaped move's peak
/// acceleration times |shaper gain|, so an identity shaper gives residual_vibration(move, ...).
/// Same validation.
double residual_vibration(const MoveProfile& move, const shaping::ImpulseSequence& shaper,
                          double frequency_hz, double zeta);

/// The general form behind the two above: the residual after steps that end at t_end_s (s, every
/// step time <= t_end_s), relative to one acceleration step of a_ref_m_s2 (> 0). For moves that are
/// not a MoveProfile (pulse_move.hpp). Same validation, plus a_ref_m_s2 finite and > 0.
double residual_vibration(const ImpulseDecomposition& steps, double t_end_s, double a_ref_m_s2,
                          double frequency_hz, double zeta);

/// Residual vibration at `count` (>= 2) evenly spaced frequencies from f_lo_hz to f_hi_hz
/// (0 < f_lo < f_hi, Hz), damping zeta held (FIGS. 70, 71, 74).
std::vector<shaping::SensitivityPoint> sensitivity_curve(const MoveProfile& move, double zeta,
                                                         double f_lo_hz, double f_hi_hz,
                                                         std::size_t count);

}  // namespace quell::profiles
