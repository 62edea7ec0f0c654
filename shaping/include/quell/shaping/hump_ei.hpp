#pragma once
/// Exact multi-hump extra-insensitive (EI) shapers for damped modes, solved from the
/// report's constraint summary ("Extra-Insensitive Shapers with an Arbitrary Number of
/// Humps in the Sensitivity Curve"). For Q humps there are Q + 2 impulses and
///   Q odd:  residual = V with zero slope at the modelling frequency; zeros at (Q+1)/2
///           frequencies on each side; humps (residual V, zero slope) at (Q-1)/2 on each side;
///   Q even: zero residual at the modelling frequency; humps at Q/2 and zeros at Q/2
///           frequencies on each side;
/// zeros and humps alternating away from the modelling frequency; unity gain; t_1 = 0.
/// With the unknown zero and hump frequencies this is a square system (4Q + 3 equations),
/// solved by damped Newton (square_solver.hpp) from the undamped equiripple closed form
/// (ei_multi_hump_undamped) with continuation in zeta.
/// This is the first piece of the design engine; the general engine (issue 3) replaces it.
/// Measured domain (largest zeta with a solution): V = 0.05: Q=1 0.69, Q=2 0.45, Q=3 0.28;
/// V = 0.1: Q=1 0.59, Q=2 0.29, Q=3 0.21 (bisection on zeta). Beyond it the outermost upper zero
/// runs off to infinity (the damped curve no longer returns to zero there) and no solution is
/// returned.

#include <vector>

#include "quell/core/expected.hpp"
#include "quell/shaping/impulse_sequence.hpp"
#include "quell/shaping/square_solver.hpp"

namespace quell::shaping {

struct HumpEiSolution {
  ImpulseSequence sequence;
  std::vector<double> zero_ratios;    ///< frequencies (/ modelling frequency) of the zeros
  std::vector<double> hump_ratios;    ///< frequencies (/ modelling frequency) of the humps
  double max_constraint_error = 0.0;  ///< largest residual of any constraint at the solution
  int newton_iterations = 0;          ///< summed over the continuation steps
};

/// Largest number of humps accepted.
inline constexpr int kMaxHumps = 12;

/// Solves the Q-hump EI for humps in [1, kMaxHumps], frequency_hz > 0, 0 <= zeta < 1,
/// 0 < vtol < 1 (throws std::invalid_argument otherwise). Returns no solution when Newton
/// does not converge or the result breaks a constraint (ordering, positive amplitudes,
/// residual <= vtol between the outer zeros); it never returns an unchecked shaper.
Expected<HumpEiSolution> solve_hump_ei(int humps, double frequency_hz, double zeta, double vtol,
                                       SolverStart start = SolverStart::kWarm);

}  // namespace quell::shaping
