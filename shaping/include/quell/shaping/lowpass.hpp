#pragma once
/// A FIR low-pass filter to put in series with a (negative) shaper so that modes above the
/// stop band are not excited (report "Controlling High-Mode Excitation", option 3, FIG. 22).

#include "quell/shaping/impulse_sequence.hpp"

namespace quell::shaping {

struct LowPass {
  double pass_hz = 1.0;
  double stop_hz = 12.0;
  int taps = 13;
  double sample_rate_hz = 100.0;
  ImpulseSequence filter;  ///< taps at k / sample_rate_hz, unity DC gain
  double delay_s =
      0.0;  ///< group delay (taps - 1) / (2 sample_rate_hz): what it adds to the shaper
};

/// Linear-phase least-squares design (the standard "firls" method: squared pass-band error
/// plus 10 x squared stop-band gain, transition band free); coefficients normalised to unity
/// gain at 0 Hz. Throws
/// std::invalid_argument unless 0 < pass_hz < stop_hz < sample_rate_hz / 2 and
/// 3 <= taps <= 4097.
LowPass design_lowpass(double pass_hz, double stop_hz, int taps, double sample_rate_hz);

}  // namespace quell::shaping
