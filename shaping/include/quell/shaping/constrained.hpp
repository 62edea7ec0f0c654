#pragma once
/// The constrained designer: shapers that are not a square system. Unknowns are the packed
/// unknowns of a SquareProblem (free amplitudes, tau_2..tau_n with tau = w_m t, free zero and
/// hump ratios); its equations become equality constraints, and to them are added
///   vibration limits   |V(ratio, zeta)| <= level at given frequency ratios,
///   peak partial sums  -P <= A_1 + ... + A_j <= P (report Eq. 2, read as a band: the shaped
///                      command stays within +-P of the unshaped maximum),
///   positivity         A_i >= 0,
///   ordered times      tau_i <= tau_{i+1}, tau_2 >= 0,
/// with an objective: minimum length (tau_n) or least squares of the vibration over sampled
/// frequencies (with the times held fixed: amplitudes on a time grid).
///
/// Least squares with no constraint beyond unity gain and positivity is a convex quadratic
/// programme and is solved exactly (primal active set on the KKT system). Everything else is
/// solved with NLopt's SLSQP and analytic gradients (the equality Jacobian is the square
/// solver's), then polished: the active constraints are solved as equations by minimum-norm
/// Newton steps so they hold to rounding, and the result is checked against every constraint.

#include <optional>
#include <string>
#include <vector>

#include "quell/core/expected.hpp"
#include "quell/shaping/square_solver.hpp"

namespace quell::shaping {

/// |V| <= level for a mode at `ratio` times the modelling frequency with damping `zeta`
/// (V as in residual_vibration, for a unity-gain sequence).
struct VibrationLimit {
  double ratio = 1.0;
  double zeta = 0.0;
  double level = 0.05;
};

/// A vibration limit in physical terms: |V| <= level for a mode at frequency_hz (damping
/// zeta). The CLI's --limit FREQ_HZ:V (report "7 Hz example": level 0.5 at a high mode).
struct ModeLimit {
  double frequency_hz = 1.0;
  double zeta = 0.0;
  double level = 0.5;
};

enum class Objective {
  kMinLength,     ///< minimise tau_n
  kLeastSquares,  ///< minimise the mean of V^2 over `samples` (times fixed at the start's)
};

struct ConstrainedProblem {
  /// Impulse count and equalities; fixed_amplitudes must be empty (amplitudes are free, with
  /// unity gain). at_model = kNone for designs with no condition at the modelling frequency.
  SquareProblem equalities;
  std::vector<VibrationLimit> limits;
  std::optional<double> peak;  ///< bound on |partial sums|
  bool positive = false;       ///< every amplitude >= 0
  /// EI-type equalities (a hump at the mode between two free zeros, free_zeros = 2): the
  /// first zero ratio <= 1 <= the second, so the zeros stay on either side of the modelling
  /// frequency. Without it a limited negative EI can move both zeros to high modes (6 and
  /// 12 times the mode), which meets the equations at half the length but is no EI shaper:
  /// 17 % vibration at +-10 %.
  bool zeros_around_mode = false;
  Objective objective = Objective::kMinLength;
  std::vector<VibrationLimit> samples;  ///< least squares only (level unused)
  /// SLSQP's evaluation budget. Degenerate optima (an impulse about to vanish or merge)
  /// converge slowly and may need thousands; most problems take 20-100.
  int max_evaluations = 500;
  /// Least squares with only unity gain and A >= 0 is a convex quadratic programme, solved
  /// exactly by an active-set method; true sends it to SLSQP instead (for cross-checks).
  bool force_slsqp = false;
};

struct ConstrainedSolution {
  SquareState state;
  double objective = 0.0;      ///< tau_n, or the mean of V^2
  double max_violation = 0.0;  ///< largest equality |residual| or limit excess
  int evaluations = 0;         ///< objective evaluations by SLSQP
};

/// A partial-sum bound held as an equation by the active-set solver:
/// sign (A_1 + ... + A_{last + 1}) = bound (sign +1: the upper bound P, -1: the lower -P).
struct ActivePartialSum {
  std::size_t last = 0;  ///< index of the last impulse summed (0-based, < impulses - 1)
  double sign = 1.0;
  double bound = 1.0;
};

/// The fast path of minimum-length designs: the constraints taken as active at the optimum,
/// every one held as an equation, and minimum tau_n on the manifold they define. Unknowns as
/// in ConstrainedProblem (free amplitudes, tau_2..tau_n, free zero and hump ratios).
struct ActiveSetProblem {
  SquareProblem equalities;              ///< unity gain, the family's equations, free humps...
  std::vector<VibrationLimit> at_level;  ///< |V(ratio, zeta)| = level (active limits, edges)
  std::vector<ActivePartialSum> partial_sums;
  /// Limits not held as rows but wanted (|V(ratio, zeta)| <= level): the descent on the
  /// manifold stops at the first step that takes one of them above its level, and returns
  /// that point with ActiveSetSolution::blocked set (an active-set method's blocking
  /// constraint: the caller adds it and goes on from there). Only limits within their level at
  /// the start are watched, and only by the descent (not by the restore onto the rows or the
  /// KKT Newton fallback). solve_min_length_active only.
  std::vector<VibrationLimit> watch;
  /// Partial sums not held as rows but wanted (sign * sum <= bound), watched like `watch`:
  /// the first to pass its bound at a descent step blocks (ActiveSetSolution::blocked =
  /// watch.size() + its index). Only sums within their bound at the start are watched.
  std::vector<ActivePartialSum> watch_sums;
  /// When the descent on the manifold stops short of a KKT point (a degenerate minimum), run
  /// KKT Newton from the restored start as well (it always runs when the restore cannot reach
  /// the rows). false: answer "no solution" at once, for callers that try many row sets and
  /// keep the best, where a second solver on a failing set costs more than it rescues.
  bool newton_after_descent = true;
  /// When the restore cannot bring the start onto the rows (they are nearly dependent there,
  /// or far), run KKT Newton from where it stalled. false: answer "no solution" at once, for
  /// callers with another row set or start to try next.
  bool newton_off_rows = true;
  /// Give up on a set once Newton crawls: on a vertex (as many rows as unknowns) after two
  /// steps in a row cut to 1/8 or less that lower |g| by under 10 %; KKT Newton after three
  /// steps in a row that lower its residual by under 10 %. For callers that try many row sets
  /// and keep the best, where a set reached only by crawling costs most and rarely wins.
  bool quit_when_crawling = false;
  /// Most minimum-norm Newton steps of the first restore onto the rows (at most
  /// max_iterations). A start already near a KKT point (a warm start) does better in KKT
  /// Newton, which walks onto the rows and to stationarity at once, than in a restore that
  /// crawls onto curved rows first.
  int restore_steps = 20;
  int max_iterations = 40;
};

struct ActiveSetSolution {
  SquareState state;
  double objective = 0.0;  ///< tau_n = w_m t_n
  /// Lagrange multipliers mu with grad tau_n + sum mu_j grad g_j = 0, one per row: the
  /// equalities' equations (equation_count order), then at_level (g = V^2 / level^2 - 1),
  /// then partial_sums (g = sign * sum - bound). A row standing for an inequality g <= 0 is
  /// rightly active when its mu >= 0.
  std::vector<double> multipliers;
  double max_equation_error = 0.0;  ///< largest |g|
  double max_stationarity = 0.0;    ///< largest |grad tau_n + J^T mu|
  int iterations = 0;
  int jacobian_evaluations = 0;
  /// The watched row that stopped the descent, or -1: then the point is a KKT point of the
  /// rows; otherwise it is a point on them, not converged, where that row passed its bound
  /// (multipliers the least-squares ones there). Limits (watch) first, then watch_sums.
  int blocked = -1;
};

/// Minimum tau_n subject to every row of `problem` held as an equation. First a few
/// minimum-norm Newton steps onto the rows; from a point on them, reduced-gradient Newton on
/// the manifold (the tangent-space Newton step on the Lagrangian, its reduced Hessian's
/// eigenvalues by magnitude so each step descends, the trial point restored onto the rows and
/// kept when tau_n falls): monotone in tau_n, quadratic near a regular minimum. Where that does
/// not converge (the restore stalled off the rows, or the descent stopped short), Newton on
/// the KKT conditions from the restored start, backtracked on the KKT residual. The Hessian
/// of the Lagrangian is analytic (evaluate_weighted_hessian). No solution when neither
/// converges (|g| <= 1e-12,
/// stationarity <= 1e-9). The caller checks what the active set
/// leaves out (positivity, order, the band) and the multipliers' signs: a KKT point is only a
/// candidate until verified.
Expected<ActiveSetSolution> solve_min_length_active(const ActiveSetProblem& problem,
                                                    double frequency_hz, double zeta,
                                                    const SquareState& start);

/// The active-set fast path for any row count below or at the unknown count: with fewer rows
/// than unknowns, solve_min_length_active; with as many (a vertex: the rows alone fix the
/// point, as when discrete band samples or partial sums bind), Newton on the rows from `start`
/// (backtracking on |g|) and the multipliers from the square system J^T mu = -grad tau_n.
/// Same rows, multiplier order and result as solve_min_length_active (max_stationarity is the
/// residual of the multiplier solve); the caller verifies as there. Throws
/// std::invalid_argument for a malformed problem (more rows than unknowns, bad rows); no
/// solution when Newton does not reach |g| <= 1e-12 or J is singular at the point.
Expected<ActiveSetSolution> solve_active_set(const ActiveSetProblem& problem, double frequency_hz,
                                             double zeta, const SquareState& start);

struct SqpSolution {
  SquareState state;
  double objective = 0.0;      ///< tau_n = w_m t_n
  double max_violation = 0.0;  ///< largest equality |residual| or inequality excess
  /// The inequalities the last quadratic subproblem held: limits (indices into
  /// ConstrainedProblem::limits) and partial sums at +-P.
  std::vector<std::size_t> active_limits;
  std::vector<ActivePartialSum> active_sums;
  int iterations = 0;
  int evaluations = 0;  ///< row evaluations (with Jacobians), line search and Hessian included
};

/// Minimum tau_n for a ConstrainedProblem with the kMinLength objective by sequential
/// quadratic programming from `start`. At each point: the equalities eliminated (their
/// minimum-norm step plus an orthonormal basis of their null space), the exact Hessian of the
/// Lagrangian reduced onto that null space (analytic, evaluate_weighted_hessian; made convex
/// by adding the squares of the
/// inequalities the last subproblem held, which leaves the curvature on their null space and
/// so the convergence rate alone, or by taking eigenvalues by magnitude), every inequality
/// linearised (limits, partial sums, ordered times, bounds), and the subproblem solved by
/// solve_dense_qp, relaxed by Powell's theta where its linearisations contradict each other.
/// The step is held to a radius (0.25 in the packed unknowns, cut to what the last line search
/// took), backtracked on the L1 merit tau_n + rho (violation) with a second-order correction
/// of the full step; the subproblem's multipliers give the next Hessian. Converges
/// quadratically near a regular minimum (typically 5 to 12 iterations from a negative
/// shaper's unlimited solution). Converged when the step is below 1e-9 and the violation below
/// 1e-10, or after a full step below 1e-6 onto a point with the violation below 1e-10 (the next
/// step, quadratically smaller, would only confirm it). When the line search fails, three steps
/// in a row are cut to 1/16 or less, the violation (above 1e-6) falls by under 10 % in four
/// iterations, or `max_iterations` pass: the last nearly converged iterate (one with a step of at
/// most 1e-3 and a violation of at most 1e-6, before or after a full step) if there was one, its
/// max_violation saying how near, otherwise no solution; no solution too when a subproblem stays
/// inconsistent. A local method, like SLSQP: the caller verifies the point (and may settle it on
/// the returned active set).
/// `known`: points other starts reached (states of the same problem); an iterate (the start
/// included) within 0.3 of one of them (packed unknowns, infinity norm) ends the run with no
/// solution ("reaches a known point"), as a second start in a first's basin adds nothing; so do
/// three iterations in a row with the violation below 0.2 and tau_n above the shortest known
/// point's ("no shorter than a known point": a start that is not winning). Throws
/// std::invalid_argument as
/// solve_constrained, for another objective, max_iterations outside [1, 1000], or as many
/// equalities as unknowns.
Expected<SqpSolution> solve_min_length_sqp(const ConstrainedProblem& problem, double frequency_hz,
                                           double zeta, const SquareState& start,
                                           int max_iterations = 40,
                                           const std::vector<SquareState>& known = {});

/// Solves from `start` (same unknowns as the problem). Throws std::invalid_argument for a
/// malformed problem (fixed amplitudes, bad limits, least squares without samples); no
/// solution when SLSQP fails or the polished point misses a constraint by more than 1e-10.
Expected<ConstrainedSolution> solve_constrained(const ConstrainedProblem& problem,
                                                double frequency_hz, double zeta,
                                                const SquareState& start);

}  // namespace quell::shaping
