#include "quell/profiles/vibration.hpp"

#include <cmath>
#include <complex>

#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"

namespace quell::profiles {

namespace {

/// The residual without validation (the sensitivity curve validates once).
double residual_unchecked(const ImpulseDecomposition& d, double t_end_s, double a_peak,
                          double frequency_hz, double zeta) {
  const double w = rad_per_s(frequency_hz);
  // shaping::vibration_vector sums A exp(zeta w t) exp(+i w_d t) = conj(A exp(-p t)), so the
  // jerk steps, whose ringing carries 1 / p, enter with 1 / conj(p).
  const std::complex<double> p_conj{-zeta * w, -w * std::sqrt(1.0 - zeta * zeta)};
  const std::complex<double> r =
      shaping::vibration_vector(d.acceleration_steps, frequency_hz, zeta, t_end_s) +
      shaping::vibration_vector(d.jerk_steps, frequency_hz, zeta, t_end_s) / p_conj;
  return std::abs(r) / a_peak;
}

}  // namespace

ImpulseDecomposition decompose(const MoveProfile& move) {
  ImpulseDecomposition d;
  // Rounding leaves changes of ~1e-16 of the peak where a ramp ends at zero; they are not steps.
  const double a_tol = 1e-12 * move.peak_acceleration_m_s2();
  const double j_tol = 1e-12 * move.jerk_m_s3().value_or(0.0);
  const auto is_step = [](double change, double tol) { return std::abs(change) > tol; };
  double a_before = 0.0;  // acceleration just before the boundary, m/s^2
  double j_before = 0.0;  // jerk just before the boundary, m/s^3
  for (const Segment& s : move.segments()) {
    if (is_step(s.a0_m_s2 - a_before, a_tol))
      d.acceleration_steps.push_back({s.t_start_s, s.a0_m_s2 - a_before});
    if (is_step(s.jerk_m_s3 - j_before, j_tol))
      d.jerk_steps.push_back({s.t_start_s, s.jerk_m_s3 - j_before});
    a_before = s.a0_m_s2 + s.jerk_m_s3 * s.duration_s;
    j_before = s.jerk_m_s3;
  }
  // At the end the move rests: acceleration and jerk return to zero.
  const double t_end = move.duration_s();
  if (is_step(a_before, a_tol)) d.acceleration_steps.push_back({t_end, -a_before});
  if (is_step(j_before, j_tol)) d.jerk_steps.push_back({t_end, -j_before});
  return d;
}

ImpulseDecomposition decompose(const MoveProfile& move, const shaping::ImpulseSequence& shaper) {
  const ImpulseDecomposition d = decompose(move);
  const auto spread = [&shaper](const std::vector<shaping::Impulse>& steps) {
    std::vector<shaping::Impulse> out;
    for (const shaping::Impulse& s : steps)
      for (const shaping::Impulse& imp : shaper.impulses())
        out.push_back({s.time_s + imp.time_s, s.amplitude * imp.amplitude});
    return out;
  };
  return {spread(d.acceleration_steps), spread(d.jerk_steps)};
}

double residual_vibration(const MoveProfile& move, const shaping::ImpulseSequence& shaper,
                          double frequency_hz, double zeta) {
  constexpr const char* kWhere = "profiles::residual_vibration";
  require_positive(kWhere, "frequency_hz", frequency_hz, "Hz");
  require_damping(kWhere, "zeta", zeta);
  return residual_unchecked(decompose(move, shaper), move.duration_s() + shaper.last_time_s(),
                            move.peak_acceleration_m_s2() * std::abs(shaper.gain()), frequency_hz,
                            zeta);
}

double residual_vibration(const MoveProfile& move, double frequency_hz, double zeta) {
  constexpr const char* kWhere = "profiles::residual_vibration";
  require_positive(kWhere, "frequency_hz", frequency_hz, "Hz");
  require_damping(kWhere, "zeta", zeta);
  return residual_unchecked(decompose(move), move.duration_s(), move.peak_acceleration_m_s2(),
                            frequency_hz, zeta);
}

double residual_vibration(const ImpulseDecomposition& steps, double t_end_s, double a_ref_m_s2,
                          double frequency_hz, double zeta) {
  constexpr const char* kWhere = "profiles::residual_vibration";
  require_positive(kWhere, "frequency_hz", frequency_hz, "Hz");
  require_damping(kWhere, "zeta", zeta);
  require_finite(kWhere, "t_end_s", t_end_s, "s");
  require_positive(kWhere, "a_ref_m_s2", a_ref_m_s2, "m/s^2");
  return residual_unchecked(steps, t_end_s, a_ref_m_s2, frequency_hz, zeta);
}

std::vector<shaping::SensitivityPoint> sensitivity_curve(const MoveProfile& move, double zeta,
                                                         double f_lo_hz, double f_hi_hz,
                                                         std::size_t count) {
  constexpr const char* kWhere = "profiles::sensitivity_curve";
  const std::vector<double> freqs = shaping::curve_frequencies(kWhere, f_lo_hz, f_hi_hz, count);
  require_damping(kWhere, "zeta", zeta);
  const ImpulseDecomposition d = decompose(move);
  std::vector<shaping::SensitivityPoint> out(count);
  for (std::size_t k = 0; k < count; ++k) {
    out[k] = {freqs[k], residual_unchecked(d, move.duration_s(), move.peak_acceleration_m_s2(),
                                           freqs[k], zeta)};
  }
  return out;
}

}  // namespace quell::profiles
