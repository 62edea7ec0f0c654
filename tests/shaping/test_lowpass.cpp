#include <cmath>

#include <gtest/gtest.h>

#include "quell/shaping/analysis.hpp"
#include "quell/shaping/lowpass.hpp"
#include "quell/shaping/negative.hpp"

using namespace quell::shaping;

TEST(LowPass, ReportExampleCutsHighModesAndKeepsTheLowMode) {
  // Report, "Controlling High-Mode Excitation": negative EI (P = 1) for 1 Hz, low-pass with pass
  // band 0-1 Hz, stop band 12-50 Hz, N = 13, 100 Hz sampling; 5 + 13 impulses in series.
  const LowPass lp = design_lowpass(1.0, 12.0, 13, 100.0);
  EXPECT_EQ(lp.filter.size(), 13u);
  EXPECT_NEAR(lp.filter.gain(), 1.0, 1e-14);
  EXPECT_NEAR(lp.delay_s, 0.06, 1e-15);
  // Linear phase: symmetric taps.
  for (std::size_t k = 0; k < 13; ++k)
    EXPECT_NEAR(lp.filter[k].amplitude, lp.filter[12 - k].amplitude, 1e-15);
  const auto neg = solve_negative(NegativeKind::kEi, 1.0, 0.0, 1.0, 0.05);
  ASSERT_TRUE(neg);
  const ImpulseSequence series = convolve(neg->sequence, lp.filter);
  // The low mode is still cancelled as designed (the filter passes 1 Hz almost unchanged) ...
  EXPECT_LT(std::abs(residual_vibration(series, 1.0, 0.0) - 0.05), 0.01);
  // ... while above the stop band the series stays far below 100%, where the negative shaper
  // alone exceeds it (FIG. 16 / FIG. 22). Measured: with the 13-tap filter 0.30 at
  // worst (at the stop-band edge; a 13-tap filter with an 11 Hz transition cannot do better).
  double alone = 0, with = 0;
  for (double f = 12.0; f <= 50.0; f += 0.05) {
    alone = std::max(alone, residual_vibration(neg->sequence, f, 0.0));
    with = std::max(with, std::abs(frequency_response(series, f)));
  }
  EXPECT_GT(alone, 1.0);
  EXPECT_LT(with, 0.35);
  EXPECT_LT(with, alone / 5);
  // "The low-pass negative input shaper is 19% longer than the original EI shaper" (13 taps of
  // 10 ms on a 0.684 s shaper): length adds (N - 1) / fs.
  EXPECT_NEAR(series.duration_s() - neg->sequence.duration_s(), 0.12, 1e-12);
}

TEST(LowPass, RejectsBadBands) {
  EXPECT_THROW((void)design_lowpass(12.0, 1.0, 13, 100.0), std::invalid_argument);
  EXPECT_THROW((void)design_lowpass(1.0, 60.0, 13, 100.0), std::invalid_argument);
  EXPECT_THROW((void)design_lowpass(1.0, 12.0, 2, 100.0), std::invalid_argument);
}
