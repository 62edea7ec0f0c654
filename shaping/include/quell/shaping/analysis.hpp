#pragma once
/// Analysis of impulse sequences: residual vibration, sensitivity, insensitivity,
/// vector diagrams and frequency response. Frequencies in Hz (undamped natural
/// frequency f_n), damping ratio zeta in [0, 1), times in s.

#include <complex>
#include <cstddef>
#include <functional>
#include <span>
#include <vector>

#include "quell/core/expected.hpp"
#include "quell/shaping/impulse_sequence.hpp"

namespace quell::shaping {

/// Residual vibration of a mode (frequency_hz, zeta) after the sequence, as a fraction
/// of the vibration an unshaped unit step leaves (DIGEST §2, report Eq. 1 of the
/// negative-shaper section), divided by the sequence's gain:
///   V = exp(-zeta w t_n) |sum A_i exp(zeta w t_i) exp(i w_d t_i)| / |sum A_i|.
/// Throws std::invalid_argument for frequency_hz <= 0, non-finite, or zeta outside [0, 1).
double residual_vibration(const ImpulseSequence& seq, double frequency_hz, double zeta);

/// The same residual for many frequencies, without re-validating the sequence.
/// Used by the sensitivity curve and the design engine's checks.
void residual_vibration(const ImpulseSequence& seq, const double* frequency_hz, std::size_t count,
                        double zeta, double* residual_out);

/// The same residual at `count` (>= 2) evenly spaced frequencies f_lo_hz + (f_hi_hz - f_lo_hz)
/// k / (count - 1), for scans: each impulse's term is rotated and decayed from one frequency to
/// the next by one complex multiply (re-anchored exactly every 32 steps) instead of an exp and
/// a sincos, so it agrees with the pointwise function to about 1e-14 of sum |A_i| / |gain|.
/// Throws std::invalid_argument unless 0 < f_lo_hz < f_hi_hz (finite), count >= 2 and zeta is
/// in [0, 1).
void residual_vibration_grid(const ImpulseSequence& seq, double f_lo_hz, double f_hi_hz,
                             std::size_t count, double zeta, double* residual_out);

/// The vibration vector of impulses of any total gain (also 0, as for the acceleration steps
/// of a rest-to-rest move), referred to the time t_ref_s (s):
///   R = sum A_i exp(-zeta w (t_ref - t_i)) exp(i w_d t_i),  w = 2 pi frequency_hz,
///   w_d = w sqrt(1 - zeta^2).
/// |R| is the ringing amplitude at t_ref relative to the initial ringing of a unit impulse (or
/// step) at t = 0; residual_vibration() is |R| at t_ref = t_n divided by the gain. The one
/// implementation of the sum. Not validated (callers check frequency_hz > 0, zeta in [0, 1)).
std::complex<double> vibration_vector(std::span<const Impulse> impulses, double frequency_hz,
                                      double zeta, double t_ref_s);

/// Slope of the residual vibration with frequency, f dV/df (dimensionless), computed
/// analytically; zero at a hump of the sensitivity curve. Same validation as above.
/// At an exact zero of V the slope is not defined and 0 is returned.
double residual_slope(const ImpulseSequence& seq, double frequency_hz, double zeta);

/// Magnitude of the k-th frequency derivative of the vibration vector at a mode,
/// |sum A_i (t_i / t_n)^k exp(-zeta w (t_n - t_i)) exp(i w_d t_i)| / sum |A_i|: zero when the
/// shaper meets k derivative constraints (ZVD: k = 1, ZVDD: k = 1, 2, ...). order k in [1, 8];
/// same validation as residual_vibration. A sequence of one impulse at t = 0 returns 0.
double vibration_derivative(const ImpulseSequence& seq, double frequency_hz, double zeta,
                            int order);

struct SensitivityPoint {
  double frequency_hz = 0.0;
  double residual = 0.0;  ///< fraction of the unshaped vibration
};

/// Residual vibration at `count` evenly spaced frequencies from f_lo_hz to f_hi_hz
/// (inclusive), damping held at zeta (report: "Sensitivity to Errors in Natural Frequency").
std::vector<SensitivityPoint> sensitivity_curve(const ImpulseSequence& seq, double zeta,
                                                double f_lo_hz, double f_hi_hz, std::size_t count);

/// The largest residual vibration on a frequency band and where it occurs.
struct BandPeak {
  double frequency_hz = 0.0;
  double residual = 0.0;
  /// Every local maximum of the residual on the band (edges included when the residual rises
  /// towards them), refined to 1e-12 relative in frequency: where a shaper's humps are.
  std::vector<SensitivityPoint> maxima;
};

/// Largest residual on [f_lo_hz, f_hi_hz] (damping zeta): a scan of `scan_points` evenly
/// spaced frequencies, each local maximum refined by golden-section search.
BandPeak band_peak(const ImpulseSequence& seq, double zeta, double f_lo_hz, double f_hi_hz,
                   std::size_t scan_points = 401);
/// A proof that the residual stays within a level on a band (band_bound).
struct BandBound {
  bool holds = false;  ///< residual <= level at every frequency of the band (proven)
  double peak = 0.0;   ///< largest residual at the frequencies evaluated (a lower bound)
  double bound = 0.0;  ///< largest upper bound over the pieces proven (when holds)
  std::size_t evaluations = 0;
};

/// Whether residual(f) <= level for every f in [f_lo_hz, f_hi_hz], proven rather than
/// sampled: with g = |C + iS|^2 as a function of w = 2 pi f, each piece [c - d, c + d] is
/// bounded by the Taylor expansion at its centre, g(c + s) <= g(c) + g'(c) s + K s^2 / 2 with
/// K = g''(c) + G3 d / 3 and G3 >= |g'''| on the whole band (G3 = 2 (S0 S3 + 3 S1 S2),
/// S_k = sum |A_i| |lambda_i|^k, lambda_i the impulses' complex exponents, |exp| <= 1);
/// a piece on which g is monotone (|g'(c)| > (|g''(c)| + G3 d) d) is bounded by g at the end
/// it rises towards, evaluated; other pieces not proven are halved. holds = false when an
/// evaluated point exceeds the level or
/// max_evaluations centres did not finish the proof (a maximum tangent to the level within
/// rounding). Cost: a few evaluations per piece, concentrated next to maxima at the level.
BandBound band_bound(const ImpulseSequence& seq, double zeta, double f_lo_hz, double f_hi_hz,
                     double level, std::size_t max_evaluations = 4096);

/// The frequencies of a sensitivity curve: `count` (>= 2) evenly spaced from f_lo_hz to f_hi_hz
/// inclusive. Throws std::invalid_argument naming `where` unless 0 < f_lo_hz < f_hi_hz (finite)
/// and count >= 2.
std::vector<double> curve_frequencies(const char* where, double f_lo_hz, double f_hi_hz,
                                      std::size_t count);

/// Band of frequencies with residual <= level around the modelling frequency.
struct InsensitivityBand {
  double level = 0.05;  ///< vibration level, fraction
  double low = 0.0;     ///< lower band edge / modelling frequency
  double high = 0.0;    ///< upper band edge / modelling frequency
  double width = 0.0;   ///< high - low: the insensitivity I
};

/// Insensitivity at `level`: the connected band of frequencies containing the modelling
/// frequency on which the residual is <= level (1e-9 slack for shapers whose hump touches
/// the level exactly), its edges normalised by the modelling frequency (DIGEST §2).
/// Edges are found by stepping outward in ratio steps of 1e-3 and bisecting to 1e-12.
/// No solution when the residual at the modelling frequency already exceeds the level,
/// or the band is not bounded by a ratio of 100 above.
Expected<InsensitivityBand> insensitivity(const ImpulseSequence& seq, double frequency_hz,
                                          double zeta, double level = 0.05);

/// The band walk behind insensitivity() for any residual function of the frequency ratio
/// (for sequences ImpulseSequence cannot hold, such as the zero-gain switch sequences of
/// constant-amplitude shapers): the connected band around ratio 1 where residual <= level
/// (+1e-9), same steps, bisection and "no solution" cases.
Expected<InsensitivityBand> band_of(const std::function<double(double)>& residual_at_ratio,
                                    double level);

/// One vector of a vector diagram (report "Vector Diagrams", "The Effects of Damping").
struct DiagramVector {
  double time_s = 0.0;
  double amplitude = 0.0;            ///< A_i
  double angle_rad = 0.0;            ///< theta_i = w_d t_i (Eq. 3)
  double effective_amplitude = 0.0;  ///< A_i exp(zeta w t_i) (Eq. 6)
  double x = 0.0;                    ///< effective_amplitude cos(theta_i)
  double y = 0.0;                    ///< effective_amplitude sin(theta_i)
};

struct VectorDiagram {
  double frequency_hz = 0.0;
  double zeta = 0.0;
  std::vector<DiagramVector> vectors;
  double resultant_x = 0.0;  ///< sum of x (Eq. 8)
  double resultant_y = 0.0;  ///< sum of y
  /// exp(-zeta w t_n) |R| / gain: equals residual_vibration().
  double residual = 0.0;
};

VectorDiagram vector_diagram(const ImpulseSequence& seq, double frequency_hz, double zeta);

/// Frequency response of the sequence as a filter, S(i w) = sum A_i exp(-i w t_i), at a
/// frequency in Hz. |S| is how much the shaper attenuates a sinusoidal command (a circle).
std::complex<double> frequency_response(const ImpulseSequence& seq, double frequency_hz);

}  // namespace quell::shaping
