#pragma once
/// Vibration measures of a simulated or measured response (report Tables 5, 8-10).

#include <cstddef>
#include <optional>

#include "quell/core/signal.hpp"

namespace quell::dynamics {

/// Amplitude (signal units) of the component at frequency_hz in the `samples` samples from
/// t_start_s on, about `settle` (the final value): 2 |sum (y_k - settle) e^{-j 2 pi f k dt}| / n.
/// This is the magnitude of an n-point FFT at the mode (the report's "1024 point FFT ... the
/// magnitude of the FFT at the vibrational frequencies"), evaluated at the mode's frequency
/// itself rather than the nearest bin, rectangular window. A decaying sinusoid gives its mean
/// amplitude over the window; only ratios between runs with the same window are meaningful.
/// Throws std::invalid_argument for a bad signal, frequency not finite and > 0, samples < 2, or a
/// window that does not fit in the record.
double fft_mode_amplitude(const Signal& response, double t_start_s, std::size_t samples,
                          double frequency_hz, double settle);

/// 2 % settling time (report Table 5): the time of the first sample after which every sample
/// stays within band * |move| of target (band = 0.02 by default, move the commanded distance,
/// non-zero), measured from the record's start. Empty when the last sample is still outside
/// (not settled within the record). Throws std::invalid_argument for bad input.
std::optional<double> settling_time_s(const Signal& response, double target, double move,
                                      double band = 0.02);

}  // namespace quell::dynamics
