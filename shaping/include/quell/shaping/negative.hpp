#pragma once
/// Negative and unity-magnitude shapers (report "Negative Input Shapers", Eqs. 1-9, Tables 1-4).
///
/// Time-optimal negative shapers with peak partial sum P have fixed amplitudes:
///   ZV: [P, -2P, P+1];  ZVD and EI: [P, -2P, 2P, -2P, P+1]
/// so only the times are unknown and the constraints form a square system (square_solver.hpp):
///   ZV: zero vibration at the mode (2 equations, t2 and t3);
///   ZVD: zero vibration and zero frequency derivative at the mode (4 equations, t2..t5);
///   EI (NEGEI.gms): vibration V with zero slope at the mode and zeros at one lower and one
///   higher frequency (6 equations; t2..t5 and the two zero frequencies).
/// Unity-magnitude ZV (UMZV, amplitudes [1, -1, 1]) is the P -> 1/2 relative of negative ZV.
/// Warm starts: Eq. 6 (undamped ZV, exact), Tables 1-4 (P = 1, 2, 3) and the power-law guesses
/// of NEGEI.gms for other P; continuation in zeta when a direct start fails.

#include <optional>
#include <string>
#include <vector>

#include "quell/core/expected.hpp"
#include "quell/shaping/band.hpp"
#include "quell/shaping/constrained.hpp"
#include "quell/shaping/impulse_sequence.hpp"
#include "quell/shaping/square_solver.hpp"

namespace quell::shaping {

enum class NegativeKind { kZv, kZvd, kEi };

/// The fixed amplitudes for peak P.
std::vector<double> negative_amplitudes(NegativeKind kind, double peak);

/// Undamped negative ZV, Eqs. 3 and 6 (exact): t2 = T/(2 pi) acos((4P^2 - 2P - 1)/(4P^2)),
/// t3 = T/(2 pi) acos((2P^2 - 2P - 1)/(2P(P+1))). peak >= 0.5 (below it Eq. 6 has no real
/// solution); throws std::invalid_argument otherwise.
ImpulseSequence negative_zv_undamped(double frequency_hz, double peak);

/// The report's curve fits (Tables 1-4) for P in {1, 2, 3}; EI for vtol 0.05 (Table 3) or 0.10
/// (Table 4). Empty when no table covers the request. Times are in damped periods T_d.
std::optional<ImpulseSequence> negative_table_fit(NegativeKind kind, double frequency_hz,
                                                  double zeta, double peak, double vtol);

struct NegativeSolution {
  ImpulseSequence sequence;
  std::vector<double> zero_ratios;  ///< EI only
  double max_equation_error = 0.0;
  int newton_iterations = 0;
  /// solve_negative_limited when a limit binds: "sqp", "active-set" or "slsqp", the solver
  /// that answered; empty when the square solver's unlimited shaper is the answer.
  std::string solver;
};

/// Solves a negative shaper exactly. peak >= 0.5 for ZV (P >= 1 for ZVD/EI is the report's
/// range; smaller P is tried and refused if the solver finds no ordered solution).
/// Verified before returning: ordered times, the vibration constraints to 1e-9, partial sums
/// <= P. Throws std::invalid_argument for bad input; no solution otherwise.
Expected<NegativeSolution> solve_negative(NegativeKind kind, double frequency_hz, double zeta,
                                          double peak, double vtol = 0.05,
                                          SolverStart start = SolverStart::kWarm);

/// A negative shaper with vibration limits at further modes (report "high-mode protection",
/// option 2): the family's constraints at the mode with the amplitudes free, partial sums in
/// [-P, P], |V| <= level at each limit, an EI's two zeros on either side of the mode,
/// minimum length (constrained.hpp, started from the unlimited shaper). When the unlimited
/// shaper already meets every limit it is the answer. solver kFast: SQP
/// (solve_min_length_sqp) from the unlimited shaper and from it with its interior amplitudes
/// scaled by 0.85, each point settled on its active set by KKT Newton (solve_active_set, which
/// checks the multipliers' signs), the shorter kept ("sqp"); where neither settles, from
/// two more scaled starts (0.94, 0.7), then the active-set loop from the unlimited shaper's
/// rows (rows leaving and joining by the multipliers' signs and the violations,
/// "active-set"); SLSQP from several starts when that finds no verified shaper; kSlsqp: SLSQP
/// only (the cross-check and the benchmark's baseline); kThorough: both, the shorter kept
/// (each is a local method on a non-convex problem: over 1200 random requests the fast path's
/// answer was longer than SLSQP's in 51, at worst by 4.8 %, and shorter in 8;
/// docs/shapers.md). Either answer is verified: the
/// family's equations to 1e-9, every limit, partial sums in [-P, P], ordered times, an EI's
/// zeros around the mode. Throws std::invalid_argument for bad input (a limit frequency not
/// > 0, level not > 0 (levels above 1 allow more than the unshaped vibration), a limit at the
/// modelling frequency); no solution when no solver finds a verified shaper.
Expected<NegativeSolution> solve_negative_limited(NegativeKind kind, double frequency_hz,
                                                  double zeta, double peak, double vtol,
                                                  const std::vector<ModeLimit>& limits,
                                                  BandSolver solver = BandSolver::kFast);

/// Unity-magnitude ZV: amplitudes [1, -1, 1], zero vibration at the mode (undamped: 0, T/6, T/3).
Expected<NegativeSolution> solve_umzv(double frequency_hz, double zeta);

}  // namespace quell::shaping
