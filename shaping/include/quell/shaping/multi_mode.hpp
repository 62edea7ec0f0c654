#pragma once
/// Shapers for several modes at once (report "Multiple-Mode Impulse Shaping Sequences").
///
/// Convolving single-mode shapers (`convolve`) always works; a direct solution of all modes'
/// constraints together is shorter. For two modes with ZVD-type constraints (zero vibration and
/// zero derivative at each mode) the direct sequence has five impulses; undamped, it is
/// symmetric and evenly spaced over 4 / (f1 + f2) (Eqs. 9-12). With theta = 2 pi f1 / (f1 + f2)
/// the amplitudes follow from Eqs. 10-11 (derived in docs/shapers.md):
///   A1 = A5 = 1 / (4 (1 - cos theta)^2),  A2 = A4 = -cos theta / (1 - cos theta)^2,
///   A3 = 1 - 2 (A1 + A2)
/// (negative for r = f2 / f1 > 3, as the report says). The three-impulse ZV-type sequence has the
/// same spacing: A1 = A3 = 1 / (4S), A2 = (2S - 1) / (2S) with S = sin^2(theta / 2) (Eqs. 15-16;
/// FIG. 31's definition of S, missing from the text, is recovered this way).

#include <vector>

#include "quell/core/expected.hpp"
#include "quell/shaping/design.hpp"
#include "quell/shaping/impulse_sequence.hpp"

namespace quell::shaping {

/// Undamped five-impulse two-mode ZVD sequence. Throws std::invalid_argument unless both
/// frequencies are finite and > 0.
ImpulseSequence two_mode_zvd_undamped(double f1_hz, double f2_hz);
/// Undamped three-impulse two-mode ZV sequence (Eqs. 15-16).
ImpulseSequence two_mode_zv_undamped(double f1_hz, double f2_hz);
/// The report's damped curve fit, Eq. 14 (a warm start; r and zeta averaged as printed).
ImpulseSequence two_mode_zvd_fit(const Mode& a, const Mode& b);

struct MultiModeSolution {
  ImpulseSequence sequence;
  double max_equation_error = 0.0;
  int newton_iterations = 0;
};

/// Direct solution for two modes: `derivatives` = 0 (ZV-type, 3 impulses) or 1 (ZVD-type,
/// 5 impulses). Positive amplitudes are required (report Eq. 8); a solution with a negative
/// impulse is refused (no solution), as for r > 3 with ZVD constraints.
Expected<MultiModeSolution> solve_two_mode_direct(const Mode& a, const Mode& b, int derivatives);

/// Direct solution for any number m >= 2 of distinct modes: m + 1 impulses (ZV-type) or
/// 2m + 1 (ZVD-type), a square system. Two modes use solve_two_mode_direct. For more, Newton
/// starts from evenly spaced binomial sequences of lengths 0.3..2 times the sum of the modes'
/// periods (35 starts, undamped; then continued in damping, shortest first); the shortest
/// solution found with positive amplitudes is returned (the system has several isolated
/// solutions; the search is not a proof of the shortest). No solution when no start leads to
/// one. Milliseconds, not microseconds: most starts fail (bench BM_Design_ThreeModeZvdDirect).
Expected<MultiModeSolution> solve_multi_mode_direct(const std::vector<Mode>& modes,
                                                    int derivatives);

}  // namespace quell::shaping
