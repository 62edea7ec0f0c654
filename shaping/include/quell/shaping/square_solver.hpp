#pragma once
/// The design engine's square-system solver: shapers whose structure (number of impulses,
/// which amplitudes are fixed, which zeros and humps the sensitivity curve has) makes the
/// constraints a square nonlinear system. Solved by damped Newton on the non-dimensional
/// unknowns (amplitudes, times w_m t, and the unknown zero and hump frequency ratios), with a
/// analytic Jacobian, from a warm start; every solution is verified by the caller.
///
/// Equations (C + iS = sum A_i exp(-zeta r (tau_n - tau_i)) exp(i r sqrt(1 - zeta^2) tau_i),
/// r = w / w_m, tau = w_m t):
///   unity gain (free amplitudes only): sum A_i = 1;
///   at the modelling frequency: a zero (C = S = 0) with `model_derivatives` zero frequency
///     derivatives of the vibration vector (sum A_i tau_i^k exp(...) = 0, k = 1..), or a hump
///     (C^2 + S^2 = V^2 and d(C^2 + S^2)/dr = 0);
///   at each free zero: C = S = 0; at each free hump: C^2 + S^2 = V^2, d/dr = 0.
///   rigid body (constant-amplitude shapers, after all the above; see RigidBody):
///     rest to rest: sum A_i tau_i / sqrt(2 d) = 0 and sum A_i tau_i^2 / (2 d) - 1 = 0;
///     constant velocity: -sum A_i tau_i / v - 1 = 0.
/// Unknowns: free amplitudes, tau_2..tau_n (tau_1 = 0), zero ratios, hump ratios.

#include <cstddef>
#include <functional>
#include <vector>

#include "quell/core/expected.hpp"
#include "quell/shaping/impulse_sequence.hpp"

namespace quell::shaping {

/// Where a solver starts: kWarm uses closed forms and published fits at the requested
/// parameters; kCold only continues from the undamped (or tabulated) solution. Both return
/// the same verified shaper; kCold exists to measure what the warm start saves (bench/).
enum class SolverStart { kWarm, kCold };

enum class ModelCondition {
  kZero,  ///< zero vibration at the modelling frequency (plus model_derivatives derivatives)
  kHump,  ///< vibration V with zero slope at the modelling frequency
  kNone,  ///< no condition at the modelling frequency (constrained designs: SI, FS, LS)
};

/// Zero vibration (and `derivatives` zero frequency derivatives of the vibration vector) at a
/// further mode, given by its frequency ratio to the modelling frequency and its own damping.
struct ExtraModeZero {
  double ratio = 2.0;
  double zeta = 0.0;
  int derivatives = 0;
};

/// Rigid-body equations of constant-amplitude (bang-bang) shapers: the amplitudes are the
/// force switches of a force limited to +-u_max acting on a body of total mass M, so the
/// rigid-body velocity after the last switch is -(u_max / M) sum A_i t_i and (when the
/// amplitudes sum to zero and that velocity is zero) the distance moved is
/// (u_max / (2 M)) sum A_i t_i^2 (report Eq. 3). With tau = w_m t these become the
/// non-dimensional conditions in the file comment, with d = M w_m^2 x_d / u_max and
/// v = M w_m v_final / u_max.
enum class RigidBody {
  kNone,              ///< no rigid-body equations (every shaper but the CAP ones)
  kRestToRest,        ///< two equations: final velocity zero, distance d (rigid_distance)
  kConstantVelocity,  ///< one equation: final velocity v (rigid_velocity)
};

struct SquareProblem {
  std::size_t impulses = 3;
  /// Fixed amplitudes (size == impulses), or empty for free amplitudes with unity gain.
  std::vector<double> fixed_amplitudes;
  ModelCondition at_model = ModelCondition::kZero;
  int model_derivatives = 0;  ///< with kZero: 0 (ZV), 1 (ZVD), 2 (ZVDD)
  double vtol = 0.05;         ///< hump height
  std::size_t free_zeros = 0;
  std::size_t free_humps = 0;
  std::vector<ExtraModeZero> extra_modes;  ///< multi-mode direct solutions
  RigidBody rigid_body = RigidBody::kNone;
  double rigid_distance = 1.0;  ///< d = M w_m^2 x_d / u_max (> 0), with kRestToRest
  double rigid_velocity = 1.0;  ///< v = M w_m v_final / u_max (> 0), with kConstantVelocity
};

/// A point of the unknown space in physical units.
struct SquareState {
  std::vector<Impulse> impulses;    ///< time_s and amplitude, t_1 = 0
  std::vector<double> zero_ratios;  ///< free zero frequencies / modelling frequency
  std::vector<double> hump_ratios;  ///< free hump frequencies / modelling frequency
};

struct SquareSolution {
  SquareState state;
  double max_equation_error = 0.0;  ///< largest |residual| of the non-dimensional equations
  int newton_iterations = 0;
};

/// Number of equations = number of unknowns for a well-posed problem; throws
/// std::invalid_argument when the counts differ (the message gives both).
void check_square(const SquareProblem& problem);

/// Newton from `start` for the mode (frequency_hz, zeta). No solution if it does not converge
/// to 1e-12 (non-dimensional) within the iteration budget.
Expected<SquareSolution> solve_square(const SquareProblem& problem, double frequency_hz,
                                      double zeta, const SquareState& start);

/// A path of problems for lambda in [0, 1]: the problem (same unknowns all along; fixed
/// amplitudes, vtol or extra modes may move) and the modelling damping at lambda.
struct Homotopy {
  std::function<SquareProblem(double)> problem;
  std::function<double(double)> zeta;
};

/// Newton continuation along a homotopy: Newton at lambda = 0 from `start`, then steps in
/// lambda with a secant predictor, doubled after success (up to max_step) and halved on
/// failure (no solution below 1e-4). The one continuation mechanism of the engine.
Expected<SquareSolution> continue_along(const Homotopy& path, double frequency_hz,
                                        const SquareState& start, double first_step = 0.25,
                                        double max_step = 0.5);

/// Continuation in damping from zeta_from to zeta_to (continue_along with steps of 0.05 in
/// zeta growing to 0.1, each times step_scale in (0, 1]: smaller steps for a path where a
/// step can land on another root).
Expected<SquareSolution> continue_in_zeta(const SquareProblem& problem, double frequency_hz,
                                          double zeta_from, double zeta_to,
                                          const SquareState& start, double step_scale = 1.0);

/// The equations of a problem that need not be square: the equality constraints of the
/// constrained designer (constrained.hpp). `unknowns` are packed as the solver packs them:
/// free amplitudes, tau_2..tau_n (tau = w_m t), zero ratios, hump ratios.
std::size_t unknown_count(const SquareProblem& problem);
std::size_t equation_count(const SquareProblem& problem);
std::vector<double> pack_state(const SquareProblem& problem, const SquareState& state,
                               double frequency_hz);
SquareState unpack_state(const SquareProblem& problem, const std::vector<double>& unknowns,
                         double frequency_hz);
/// Equation values (equation_count) and, when jacobian_row_major is not null, the analytic
/// Jacobian (equation_count x unknown_count, row-major) at the packed unknowns.
void evaluate_equations(const SquareProblem& problem, double zeta, const double* unknowns,
                        double* values, double* jacobian_row_major);

/// The analytic Hessian (unknown_count x unknown_count, symmetric) of sum_k weights[k] f_k at
/// the packed unknowns, f the equations of evaluate_equations (weights has equation_count
/// values), every kind of equation included: the Hessian of a Lagrangian.
void evaluate_weighted_hessian(const SquareProblem& problem, double zeta, const double* unknowns,
                               const double* weights, double* hessian);

}  // namespace quell::shaping
