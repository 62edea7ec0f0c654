#include "quell/shaping/constrained.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include <Eigen/Dense>
#include <nlopt.hpp>

#include "quell/core/validate.hpp"
#include "quell/shaping/dense_qp.hpp"

namespace quell::shaping {

namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The vibration vectors C + iS at a list of (ratio, zeta) pairs, as the equations of a
// square-solver problem with one zero-vibration "extra mode" per pair: rows 1 + 2k and
// 2 + 2k are C_k and S_k (row 0 is the unity gain), columns the amplitudes and times.
SquareProblem vector_problem(std::size_t impulses, const std::vector<VibrationLimit>& at) {
  SquareProblem p;
  p.impulses = impulses;
  p.at_model = ModelCondition::kNone;
  for (const VibrationLimit& l : at) p.extra_modes.push_back({l.ratio, l.zeta, 0});
  return p;
}

// |V|^2 / level^2 - 1 at each limit (`vectors` = vector_problem(n, limits)) and, when `grad`
// is not null, its gradient by the 2n - 1 amplitude and time columns (row-major, one row per
// limit): the one formula of the vibration-limit rows, SLSQP's inequalities and the active-set
// solver's equations.
void limit_rows(const SquareProblem& vectors, const std::vector<VibrationLimit>& limits,
                double zeta, const double* z, double* out, double* grad) {
  const auto rows = static_cast<Eigen::Index>(equation_count(vectors));
  const auto cols = static_cast<Eigen::Index>(2 * vectors.impulses - 1);
  // Kept per thread (resized only when the shape changes): this runs at every row evaluation.
  thread_local Eigen::VectorXd values;
  thread_local RowMatrix jac;
  values.resize(rows);
  jac.resize(grad != nullptr ? rows : 0, grad != nullptr ? cols : 0);
  evaluate_equations(vectors, zeta, z, values.data(), grad != nullptr ? jac.data() : nullptr);
  const auto k = static_cast<Eigen::Index>(limits.size());
  for (Eigen::Index j = 0; j < k; ++j) {
    const double l2 =
        limits[static_cast<std::size_t>(j)].level * limits[static_cast<std::size_t>(j)].level;
    const double c = values(1 + 2 * j), s = values(2 + 2 * j);
    out[j] = (c * c + s * s) / l2 - 1.0;
    if (grad != nullptr)
      Eigen::Map<RowMatrix>(grad, k, cols).row(j) =
          (2.0 / l2) * (c * jac.row(1 + 2 * j) + s * jac.row(2 + 2 * j));
  }
}

struct Evaluator {
  const ConstrainedProblem* problem = nullptr;
  double zeta = 0.0;
  std::size_t n = 0;          // impulses
  std::size_t unknowns = 0;   // of the equality problem
  bool fixed_times = false;   // least squares: only the amplitudes are variables
  std::vector<double> fixed;  // the full packed unknowns (times used when fixed_times)
  SquareProblem limit_vectors, sample_vectors;
  std::size_t equalities = 0;
  std::size_t inequalities = 0;
  int evaluations = 0;

  [[nodiscard]] std::size_t variables() const { return fixed_times ? n : unknowns; }
  [[nodiscard]] std::size_t amp_and_time_columns() const { return 2 * n - 1; }

  // Full packed unknowns from the optimiser's variables.
  [[nodiscard]] std::vector<double> full(const double* x) const {
    std::vector<double> z = fixed;
    std::copy(x, x + variables(), z.begin());
    return z;
  }

  // C_k, S_k and their gradients (by the optimiser's variables) at the given vector problem.
  void vectors(const SquareProblem& vp, const std::vector<double>& z, Eigen::VectorXd& values,
               RowMatrix& jac, bool with_jacobian) const {
    const auto rows = static_cast<Eigen::Index>(equation_count(vp));
    const auto cols = static_cast<Eigen::Index>(amp_and_time_columns());
    values.resize(rows);
    if (with_jacobian) jac.resize(rows, cols);
    evaluate_equations(vp, zeta, z.data(), values.data(), with_jacobian ? jac.data() : nullptr);
  }

  void equality_values(const double* x, double* out, double* grad) const {
    if (!fixed_times) {  // every unknown a variable: straight into the caller's arrays
      evaluate_equations(problem->equalities, zeta, x, out, grad);
      return;
    }
    const std::vector<double> z = full(x);
    const auto e = static_cast<Eigen::Index>(equalities);
    const auto m = static_cast<Eigen::Index>(unknowns);
    RowMatrix jac(e, m);
    evaluate_equations(problem->equalities, zeta, z.data(), out, grad ? jac.data() : nullptr);
    if (grad != nullptr) {
      const auto v = static_cast<Eigen::Index>(variables());
      Eigen::Map<RowMatrix>(grad, e, v) = jac.leftCols(v);
    }
  }

  // With `linear_jacobian` false, the Jacobian's linear rows (partial sums, ordered times) are
  // left as the caller holds them (constant: filled by an earlier call) and only the limits'
  // are written.
  void inequality_values(const double* x, double* out, double* grad,
                         bool linear_jacobian = true) const {
    thread_local std::vector<double> z_kept;
    const double* z = x;  // the full packed unknowns
    if (fixed_times) {
      z_kept = full(x);
      z = z_kept.data();
    }
    const auto v = static_cast<Eigen::Index>(variables());
    Eigen::Map<RowMatrix> g(grad, static_cast<Eigen::Index>(inequalities), v);
    if (grad != nullptr && linear_jacobian) g.setZero();
    Eigen::Index k = 0;
    if (!problem->limits.empty()) {
      const auto nl = static_cast<Eigen::Index>(problem->limits.size());
      const auto cols = static_cast<Eigen::Index>(amp_and_time_columns());
      thread_local RowMatrix lg;
      lg.resize(grad != nullptr ? nl : 0, grad != nullptr ? cols : 0);
      limit_rows(limit_vectors, problem->limits, zeta, z, out + k,
                 grad != nullptr ? lg.data() : nullptr);
      // The vectors depend on amplitudes and times only (the first columns); zero and hump
      // ratio columns of the gradient stay 0.
      const Eigen::Index w = std::min(v, cols);
      if (grad != nullptr) g.block(k, 0, nl, w) = lg.leftCols(w);
      k += nl;
    }
    if (problem->peak) {
      double partial = 0.0;
      for (std::size_t j = 0; j + 1 < n; ++j) {
        partial += z[j];
        out[k] = partial - *problem->peak;
        out[k + 1] = -partial - *problem->peak;
        if (grad != nullptr && linear_jacobian)
          for (std::size_t i = 0; i <= j; ++i) {
            g(k, static_cast<Eigen::Index>(i)) = 1.0;
            g(k + 1, static_cast<Eigen::Index>(i)) = -1.0;
          }
        k += 2;
      }
    }
    if (!fixed_times) {
      // tau_i - tau_{i+1} <= 0 for i = 2..n-1 (tau_2 >= 0 is a bound).
      for (std::size_t i = 2; i + 1 <= n; ++i) {
        const std::size_t a = n + i - 2, b = a + 1;  // columns of tau_i, tau_{i+1}
        out[k] = z[a] - z[b];
        if (grad != nullptr && linear_jacobian) {
          g(k, static_cast<Eigen::Index>(a)) = 1.0;
          g(k, static_cast<Eigen::Index>(b)) = -1.0;
        }
        ++k;
      }
    }
  }

  double objective(const double* x, double* grad) {
    ++evaluations;
    const auto v = static_cast<Eigen::Index>(variables());
    if (problem->objective == Objective::kMinLength) {
      if (grad != nullptr) {
        std::fill(grad, grad + v, 0.0);
        grad[2 * n - 2] = 1.0;
      }
      return x[2 * n - 2];
    }
    const std::vector<double> z = full(x);
    Eigen::VectorXd values;
    RowMatrix jac;
    vectors(sample_vectors, z, values, jac, grad != nullptr);
    const double w = 1.0 / static_cast<double>(problem->samples.size());
    double f = 0.0;
    Eigen::RowVectorXd gr = Eigen::RowVectorXd::Zero(v);
    for (std::size_t j = 0; j < problem->samples.size(); ++j) {
      const auto rc = static_cast<Eigen::Index>(1 + 2 * j), rs = rc + 1;
      const double c = values(rc), s = values(rs);
      f += w * (c * c + s * s);
      if (grad != nullptr)
        gr += (2.0 * w) * (c * jac.row(rc).leftCols(v) + s * jac.row(rs).leftCols(v));
    }
    if (grad != nullptr) Eigen::Map<Eigen::RowVectorXd>(grad, v) = gr;
    return f;
  }
};

double nlopt_objective(unsigned, const double* x, double* grad, void* data) {
  return static_cast<Evaluator*>(data)->objective(x, grad);
}
void nlopt_equalities(unsigned, double* out, unsigned, const double* x, double* grad, void* data) {
  static_cast<Evaluator*>(data)->equality_values(x, out, grad);
}
void nlopt_inequalities(unsigned, double* out, unsigned, const double* x, double* grad,
                        void* data) {
  static_cast<Evaluator*>(data)->inequality_values(x, out, grad);
}

// The variables' bounds lo <= x <= hi (infinite where there is none).
struct Bounds {
  std::vector<double> lo, hi;
};

// Every constraint as g(x) (equalities: |g| -> 0; inequalities: g <= 0) with its Jacobian,
// and the bounds as inequalities lo - x <= 0, then x - hi <= 0 (-inf where unbounded).
struct AllConstraints {
  Eigen::VectorXd eq, ineq;
  RowMatrix jeq, jineq;
  // jineq's constant rows (partial sums, ordered times, bounds) are filled: a later call into
  // the same storage writes only the limits' rows (zeroing and refilling the rest was a fifth
  // of the SQP's row evaluations, 3 % of a limited negative EI design).
  bool linear_rows = false;
};

// all_constraints into `a`, its storage kept when the sizes are (the SQP's line search
// evaluates every trial point).
void all_constraints(const Evaluator& ev, const Eigen::VectorXd& x, const Bounds& bounds,
                     AllConstraints& a) {
  const auto v = static_cast<Eigen::Index>(ev.variables());
  a.eq.resize(static_cast<Eigen::Index>(ev.equalities));
  a.jeq.resize(a.eq.size(), v);
  ev.equality_values(x.data(), a.eq.data(), a.jeq.data());
  const auto ni = static_cast<Eigen::Index>(ev.inequalities);
  a.ineq.resize(ni + 2 * v);
  const bool fill = !a.linear_rows || a.jineq.rows() != ni + 2 * v || a.jineq.cols() != v;
  if (fill) a.jineq.setZero(ni + 2 * v, v);
  // Row-major: the inequalities' rows are the first ni * v entries.
  if (ni > 0) ev.inequality_values(x.data(), a.ineq.data(), a.jineq.data(), fill);
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < v; ++i) {
    const double lo = bounds.lo[static_cast<std::size_t>(i)];
    const double hi = bounds.hi[static_cast<std::size_t>(i)];
    a.ineq(ni + i) = std::isfinite(lo) ? lo - x(i) : kNone;
    a.ineq(ni + v + i) = std::isfinite(hi) ? x(i) - hi : kNone;
    if (fill) {
      a.jineq(ni + i, i) = -1.0;
      a.jineq(ni + v + i, i) = 1.0;
    }
  }
  a.linear_rows = true;
}

AllConstraints all_constraints(const Evaluator& ev, const Eigen::VectorXd& x,
                               const Bounds& bounds) {
  AllConstraints a;
  all_constraints(ev, x, bounds, a);
  return a;
}

double violation(const AllConstraints& a) {
  double worst = a.eq.size() > 0 ? a.eq.lpNorm<Eigen::Infinity>() : 0.0;
  for (Eigen::Index i = 0; i < a.ineq.size(); ++i) worst = std::max(worst, a.ineq(i));
  return worst;
}

// Minimum-norm Newton on the equalities and the active inequalities: the point moves as little
// as possible onto the manifold where they hold exactly.
void polish(const Evaluator& ev, Eigen::VectorXd& x, const Bounds& bounds, double active_within) {
  const double kActive = active_within;
  const AllConstraints a0 = all_constraints(ev, x, bounds);
  std::vector<Eigen::Index> active;
  for (Eigen::Index i = 0; i < a0.ineq.size(); ++i)
    if (a0.ineq(i) > -kActive) active.push_back(i);
  for (int it = 0; it < 8; ++it) {
    const AllConstraints a = all_constraints(ev, x, bounds);
    const auto rows = a.eq.size() + static_cast<Eigen::Index>(active.size());
    RowMatrix j(rows, x.size());
    Eigen::VectorXd g(rows);
    j.topRows(a.eq.size()) = a.jeq;
    g.head(a.eq.size()) = a.eq;
    for (std::size_t k = 0; k < active.size(); ++k) {
      j.row(a.eq.size() + static_cast<Eigen::Index>(k)) = a.jineq.row(active[k]);
      g(a.eq.size() + static_cast<Eigen::Index>(k)) = a.ineq(active[k]);
    }
    if (g.lpNorm<Eigen::Infinity>() < 1e-15) break;
    const Eigen::VectorXd step = j.completeOrthogonalDecomposition().solve(-g);
    if (!step.allFinite()) break;
    x += step;
  }
}

// Least squares whose only constraints are unity gain and A >= 0 (amplitudes on a fixed
// time grid): mean V^2 = A^T Q A with Q = M^T M / K, M the sample vectors' rows C_k, S_k (linear
// in A), a convex quadratic programme. Solved exactly by the primal active-set method on its
// KKT system 2 Q_FF A_F + nu 1 = 0, 1^T A_F = 1 over the free set F, from equal amplitudes.
// Empty when the KKT system is singular (the caller falls back to SLSQP).
std::optional<Eigen::VectorXd> least_squares_qp(const Evaluator& ev) {
  const auto n = static_cast<Eigen::Index>(ev.n);
  const auto k = static_cast<Eigen::Index>(ev.problem->samples.size());
  Eigen::VectorXd values;
  RowMatrix jac;
  ev.vectors(ev.sample_vectors, ev.fixed, values, jac, true);
  const Eigen::MatrixXd m = jac.block(1, 0, 2 * k, n);
  const Eigen::MatrixXd q = (m.transpose() * m) / static_cast<double>(k);
  Eigen::VectorXd a = Eigen::VectorXd::Constant(n, 1.0 / static_cast<double>(n));
  std::vector<bool> is_free(static_cast<std::size_t>(n), true);
  for (int iteration = 0; iteration < 4 * n + 20; ++iteration) {
    std::vector<Eigen::Index> f;
    for (Eigen::Index i = 0; i < n; ++i)
      if (is_free[static_cast<std::size_t>(i)]) f.push_back(i);
    const auto nf = static_cast<Eigen::Index>(f.size());
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(nf + 1, nf + 1);
    for (Eigen::Index r = 0; r < nf; ++r) {
      for (Eigen::Index c = 0; c < nf; ++c) kkt(r, c) = 2.0 * q(f[r], f[c]);
      kkt(r, nf) = kkt(nf, r) = 1.0;
    }
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nf + 1);
    rhs(nf) = 1.0;
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(kkt);
    if (!lu.isInvertible()) return std::nullopt;
    const Eigen::VectorXd sol = lu.solve(rhs);
    // Step from the feasible a towards the free-set minimum, stopping where an amplitude
    // reaches zero (that impulse is then fixed at zero).
    double alpha = 1.0;
    Eigen::Index blocking = -1;
    for (Eigen::Index r = 0; r < nf; ++r) {
      const double ai = a(f[r]), xi = sol(r);
      if (xi < 0.0 && ai - xi > 0.0 && ai / (ai - xi) < alpha) {
        alpha = ai / (ai - xi);
        blocking = f[r];
      }
    }
    for (Eigen::Index r = 0; r < nf; ++r) a(f[r]) += alpha * (sol(r) - a(f[r]));
    if (blocking >= 0) {
      a(blocking) = 0.0;
      is_free[static_cast<std::size_t>(blocking)] = false;
      continue;
    }
    // At the free-set minimum: a fixed impulse whose multiplier 2 (Q a)_i + nu is negative
    // lowers the objective when released.
    const double nu = sol(nf);
    const Eigen::VectorXd g = 2.0 * q * a;
    Eigen::Index release = -1;
    double most_negative = -1e-14;
    for (Eigen::Index i = 0; i < n; ++i)
      if (!is_free[static_cast<std::size_t>(i)] && g(i) + nu < most_negative) {
        most_negative = g(i) + nu;
        release = i;
      }
    if (release < 0) return a;
    is_free[static_cast<std::size_t>(release)] = true;
  }
  return std::nullopt;
}

// The checks solve_constrained and solve_min_length_active share: a design frequency and
// damping, free amplitudes, at least two impulses, and valid vibration limits (named `field`).
void check_free_amplitude_problem(const char* where, double frequency_hz, double zeta,
                                  const SquareProblem& eqp,
                                  const std::vector<VibrationLimit>& limits,
                                  const std::string& field) {
  require_positive(where, "frequency_hz", frequency_hz, "Hz");
  require_damping(where, "zeta", zeta);
  if (!eqp.fixed_amplitudes.empty())
    fail_input(where, "equalities.fixed_amplitudes must be empty (amplitudes are free)");
  if (eqp.impulses < 2)
    fail_input(where, "impulses = " + std::to_string(eqp.impulses) + " must be >= 2");
  for (const VibrationLimit& l : limits) {
    require_positive(where, field + ".ratio", l.ratio);
    require_damping(where, field + ".zeta", l.zeta);
    require_positive(where, field + ".level", l.level);
  }
}

// The evaluator of a checked problem from `start` (the packed unknowns' times and ratios kept
// when least squares fixes the times).
Evaluator evaluator_of(const char* where, const ConstrainedProblem& problem, double frequency_hz,
                       double zeta, const SquareState& start) {
  const SquareProblem& eqp = problem.equalities;
  Evaluator ev;
  ev.problem = &problem;
  ev.zeta = zeta;
  ev.n = eqp.impulses;
  ev.unknowns = unknown_count(eqp);
  ev.equalities = equation_count(eqp);
  ev.fixed_times = problem.objective == Objective::kLeastSquares;
  ev.fixed = pack_state(eqp, start, frequency_hz);
  ev.limit_vectors = vector_problem(ev.n, problem.limits);
  ev.sample_vectors = vector_problem(ev.n, problem.samples);
  ev.inequalities =
      problem.limits.size() + (problem.peak ? 2 * (ev.n - 1) : 0) + (ev.fixed_times ? 0 : ev.n - 2);
  if (problem.zeros_around_mode && (eqp.free_zeros != 2 || ev.fixed_times))
    fail_input(where, "zeros_around_mode needs two free zero ratios (free_zeros = " +
                          std::to_string(eqp.free_zeros) + ") and free times");
  if (!ev.fixed_times && ev.equalities > ev.variables())
    fail_input(where, "the problem has " + std::to_string(ev.equalities) +
                          " equality constraints for " + std::to_string(ev.variables()) +
                          " unknowns");
  return ev;
}

// The variables' bounds: amplitudes >= 0 when positive, tau_2..tau_n >= 0, zero and hump
// ratios >= 1e-3, and with zeros_around_mode the first zero ratio <= 1 <= the second.
Bounds bounds_of(const Evaluator& ev) {
  const std::size_t nv = ev.variables();
  Bounds b{std::vector<double>(nv, -std::numeric_limits<double>::infinity()),
           std::vector<double>(nv, std::numeric_limits<double>::infinity())};
  if (ev.problem->positive)
    for (std::size_t i = 0; i < ev.n; ++i) b.lo[i] = 0.0;
  if (!ev.fixed_times) {
    for (std::size_t i = ev.n; i < 2 * ev.n - 1; ++i) b.lo[i] = 0.0;
    for (std::size_t i = 2 * ev.n - 1; i < nv; ++i) b.lo[i] = 1e-3;  // zero and hump ratios
    if (ev.problem->zeros_around_mode) {
      b.hi[2 * ev.n - 1] = 1.0;
      b.lo[2 * ev.n] = 1.0;
    }
  }
  return b;
}

}  // namespace

Expected<ConstrainedSolution> solve_constrained(const ConstrainedProblem& problem,
                                                double frequency_hz, double zeta,
                                                const SquareState& start) {
  constexpr const char* kWhere = "shaping::solve_constrained";
  const SquareProblem& eqp = problem.equalities;
  check_free_amplitude_problem(kWhere, frequency_hz, zeta, eqp, problem.limits, "limits");
  if (problem.peak) require_positive(kWhere, "peak", *problem.peak);
  if (problem.objective == Objective::kLeastSquares && problem.samples.empty())
    fail_input(kWhere, "samples is empty; least squares needs at least one sample frequency");
  for (const VibrationLimit& l : problem.samples) {
    require_positive(kWhere, "samples.ratio", l.ratio);
    require_damping(kWhere, "samples.zeta", l.zeta);
  }

  Evaluator ev = evaluator_of(kWhere, problem, frequency_hz, zeta, start);
  const std::size_t nv = ev.variables();
  const Bounds bounds = bounds_of(ev);
  // A verified point becomes the solution (bounds met to rounding are met).
  auto finish = [&](Eigen::VectorXd xv, double worst) -> Expected<ConstrainedSolution> {
    if (!(worst <= 1e-10))
      return no_solution("no point meets every constraint (largest violation " +
                         format_number(worst) + ")");
    for (Eigen::Index i = 0; i < xv.size(); ++i)
      xv(i) = std::clamp(xv(i), bounds.lo[static_cast<std::size_t>(i)],
                         bounds.hi[static_cast<std::size_t>(i)]);
    ConstrainedSolution sol;
    sol.objective = ev.objective(xv.data(), nullptr);
    sol.max_violation = std::max(0.0, worst);
    sol.evaluations = ev.evaluations;
    sol.state = unpack_state(eqp, ev.full(xv.data()), frequency_hz);
    return sol;
  };
  if (ev.fixed_times && problem.positive && problem.limits.empty() && !problem.peak &&
      ev.equalities == 1 && !problem.force_slsqp) {
    if (auto a = least_squares_qp(ev))
      return finish(*a, violation(all_constraints(ev, *a, bounds)));
  }
  std::vector<double> x(ev.fixed.begin(), ev.fixed.begin() + static_cast<std::ptrdiff_t>(nv));
  for (std::size_t i = 0; i < nv; ++i) x[i] = std::clamp(x[i], bounds.lo[i], bounds.hi[i]);

  nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(nv));
  opt.set_lower_bounds(bounds.lo);
  opt.set_upper_bounds(bounds.hi);
  opt.set_min_objective(nlopt_objective, &ev);
  if (ev.equalities > 0)
    opt.add_equality_mconstraint(nlopt_equalities, &ev, std::vector<double>(ev.equalities, 1e-13));
  if (ev.inequalities > 0)
    opt.add_inequality_mconstraint(nlopt_inequalities, &ev,
                                   std::vector<double>(ev.inequalities, 1e-13));
  opt.set_xtol_rel(1e-13);
  opt.set_ftol_abs(1e-15);
  require_in_range(kWhere, "max_evaluations", problem.max_evaluations, 1, true, 1000000, true);
  opt.set_maxeval(problem.max_evaluations);
  // SLSQP reports "roundoff limited" when its line search stalls, often short of the optimum
  // on degenerate problems (impulses about to merge); a restart from the stall point resets
  // its quasi-Newton matrix.
  double best = 0.0;
  for (int attempt = 0; attempt < 4; ++attempt) {
    try {
      opt.optimize(x, best);
      break;
    } catch (const nlopt::roundoff_limited&) {
      continue;
    } catch (const std::exception& e) {
      return no_solution(std::string("SLSQP failed: ") + e.what());
    }
  }
  Eigen::VectorXd xv = Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(nv));
  if (!xv.allFinite()) return no_solution("SLSQP returned a non-finite point");
  // Constraints within `active` of their bound are taken as active. SLSQP stopped short (the
  // evaluation budget on a degenerate optimum) leaves them further away: wider thresholds are
  // tried until a polished point meets every constraint.
  double worst = std::numeric_limits<double>::infinity();
  Eigen::VectorXd polished;
  for (const double active : {1e-7, 1e-5, 1e-3}) {
    Eigen::VectorXd trial = xv;
    polish(ev, trial, bounds, active);
    const double w = violation(all_constraints(ev, trial, bounds));
    if (w < worst) {
      worst = w;
      polished = trial;
    }
    if (worst <= 1e-12) break;
  }
  // Within the verified 1e-10, bounds met only to rounding (a time of -1e-29 s) are met.
  return finish(polished, worst);
}

namespace {

// A crawling Newton step: the line search cut it to `lambda` <= 1/8 and it lowered |g| from
// `before` to `after` by under 10 %. The restore and vertex Newton give up after two in a row
// (newton_off_rows = false, quit_when_crawling).
bool crawled(double lambda, double before, double after) {
  return lambda <= 0.125 && after > 0.9 * before;
}

// The rows of an active-set problem: g (k) and its Jacobian (k x m) at x.
struct ActiveRows {
  const ActiveSetProblem* p = nullptr;
  double zeta = 0.0;
  std::size_t n = 0, m = 0, ke = 0, kl = 0, kp = 0;
  SquareProblem level_vectors;
  RowMatrix jeq, jl;  // scratch

  [[nodiscard]] std::size_t rows() const { return ke + kl + kp; }

  void eval(const Eigen::VectorXd& x, Eigen::VectorXd& g, RowMatrix& jac) {
    const auto ie = static_cast<Eigen::Index>(ke), il = static_cast<Eigen::Index>(kl);
    const auto mm = static_cast<Eigen::Index>(m);
    g.resize(static_cast<Eigen::Index>(rows()));
    jac.setZero(static_cast<Eigen::Index>(rows()), mm);
    jeq.resize(ie, mm);
    evaluate_equations(p->equalities, zeta, x.data(), g.data(), jeq.data());
    jac.topRows(ie) = jeq;
    if (kl > 0) {
      jl.resize(il, static_cast<Eigen::Index>(2 * n - 1));
      limit_rows(level_vectors, p->at_level, zeta, x.data(), g.data() + ie, jl.data());
      jac.block(ie, 0, il, jl.cols()) = jl;
    }
    for (std::size_t j = 0; j < kp; ++j) {
      const ActivePartialSum& b = p->partial_sums[j];
      const auto r = static_cast<Eigen::Index>(ke + kl + j);
      double sum = 0.0;
      for (std::size_t i = 0; i <= b.last; ++i) {
        sum += x(static_cast<Eigen::Index>(i));
        jac(r, static_cast<Eigen::Index>(i)) = b.sign;
      }
      g(r) = b.sign * sum - b.bound;
    }
  }

  // The Hessian (m x m) of mu^T g, the Lagrangian's (tau_n is linear), analytic: the
  // equalities' by evaluate_weighted_hessian; each level row g = (C^2 + S^2) / l^2 - 1 adds
  // (2 mu / l^2) (grad C grad C^T + grad S grad S^T + C H_C + S H_S) on the amplitude and
  // time columns; partial sums are linear.
  void hessian(const Eigen::VectorXd& x, const Eigen::VectorXd& mu, Eigen::MatrixXd& h) {
    const auto mm = static_cast<Eigen::Index>(m);
    h.resize(mm, mm);
    evaluate_weighted_hessian(p->equalities, zeta, x.data(), mu.data(), h.data());
    if (kl == 0) return;
    const auto c = static_cast<Eigen::Index>(2 * n - 1);
    const auto e = static_cast<Eigen::Index>(1 + 2 * kl);
    lv.resize(e);
    lj.resize(e, c);
    evaluate_equations(level_vectors, zeta, x.data(), lv.data(), lj.data());
    lw.setZero(e);
    for (std::size_t j = 0; j < kl; ++j) {
      const double l = p->at_level[j].level;
      const double s = 2.0 * mu(static_cast<Eigen::Index>(ke + j)) / (l * l);
      const auto rc = static_cast<Eigen::Index>(1 + 2 * j), rs = rc + 1;
      lw(rc) = s * lv(rc);
      lw(rs) = s * lv(rs);
      // The outer products in place (as an expression they went through two temporaries).
      for (Eigen::Index b = 0; b < c; ++b)
        for (Eigen::Index a = 0; a < c; ++a)
          h(a, b) += s * (lj(rc, a) * lj(rc, b) + lj(rs, a) * lj(rs, b));
    }
    hl.resize(c, c);
    evaluate_weighted_hessian(level_vectors, zeta, x.data(), lw.data(), hl.data());
    h.topLeftCorner(c, c) += hl;
  }
  Eigen::VectorXd lv, lw, trial;
  RowMatrix lj;
  Eigen::MatrixXd hl;

  // Backtracking on |g| along `step` from x (halving from 1 down to 1e-3): the first lambda
  // whose point has finite rows with |g| below `norm0`, or 0 when none does. The rows at
  // x + lambda step are left in g_out / jac_out; `evaluations` counts the row evaluations.
  double backtrack(const Eigen::VectorXd& x, const Eigen::VectorXd& step, double norm0,
                   Eigen::VectorXd& g_out, RowMatrix& jac_out, int& evaluations) {
    for (double lambda = 1.0; lambda > 1e-3; lambda *= 0.5) {
      trial = x + lambda * step;  // kept: no allocation per trial point
      eval(trial, g_out, jac_out);
      ++evaluations;
      if (g_out.allFinite() && g_out.norm() < norm0) return lambda;
    }
    return 0.0;
  }
};

// J^T (J: k x m, k <= m) factored as Q [R; 0] by Householder reflections, Q = H_0 ... H_{k-1}
// (m x m, orthogonal: its first k columns Q_1 span J's rows, the rest Z J's null space) and R
// (k x k, upper triangular; J^T = Q_1 R). The reflections are Eigen's (each maps its column
// onto -sign(x_0) |x| e_1), in plain loops: at these sizes (m about 11) Eigen's blocked
// HouseholderQR and the forming of householderQ() cost several times as much, and they ran
// at every step of the SQP and active-set solvers. Only Z is formed; Q_1 is applied through
// the reflections (forming it was half of the factorisation's cost, and the SQP needs only
// Q_1 w and Q_1^T y).
struct OrthogonalFactor {
  Eigen::MatrixXd a, v, r, z;  // a: the reflected J^T; v: the reflection vectors
  Eigen::VectorXd scale;
  Eigen::Index k = 0, m = 0;

  // H = I - s u u^T applied to a whole column y of `rows` entries (u is zero above its first
  // row, so the sums and updates are those of the rows from it on); the sum in two chains of
  // additions (q1 and q1t apply the reflections one after another to one vector, where a
  // single chain's latency was most of their time). With ROWS > 0 the loops unroll.
  template <int ROWS>
  static void reflect(const double* u, double s, double* y, Eigen::Index rows) {
    const Eigen::Index len = ROWS > 0 ? ROWS : rows;
    double d0 = 0.0, d1 = 0.0;
    Eigen::Index i = 0;
    for (; i + 1 < len; i += 2) {
      d0 += u[i] * y[i];
      d1 += u[i + 1] * y[i + 1];
    }
    if (i < len) d0 += u[i] * y[i];
    const double f = s * (d0 + d1);
    for (i = 0; i < len; ++i) y[i] -= f * u[i];
  }

  // The factorisation for m = M columns of J when M > 0 (unrolled), else j.cols().
  template <int M>
  void factor_sized(const RowMatrix& j) {
    k = j.rows();
    m = M > 0 ? M : j.cols();
    a = j.transpose();
    v.setZero(m, k);
    scale.resize(k);
    for (Eigen::Index c = 0; c < k; ++c) {
      const Eigen::Index len = m - c;
      const double* x = &a(c, c);
      double* u = &v(c, c);
      double norm2 = 0.0;
      for (Eigen::Index i = 0; i < len; ++i) {
        u[i] = x[i];
        norm2 += x[i] * x[i];
      }
      const double norm = std::sqrt(norm2);
      u[0] -= x[0] >= 0.0 ? -norm : norm;
      double uu = 0.0;
      for (Eigen::Index i = 0; i < len; ++i) uu += u[i] * u[i];
      scale(c) = uu > 0.0 ? 2.0 / uu : 0.0;  // no reflection for a zero column
      for (Eigen::Index col = c; col < k; ++col) reflect<M>(&v(0, c), scale(c), &a(0, col), m);
    }
    r = a.topRows(k).triangularView<Eigen::Upper>();
    // Z = Q [0; I]: each unit column reflected, the last reflection first.
    z.setZero(m, m - k);
    for (Eigen::Index col = 0; col < m - k; ++col) z(k + col, col) = 1.0;
    for (Eigen::Index c = k - 1; c >= 0; --c)
      for (Eigen::Index col = 0; col < m - k; ++col) reflect<M>(&v(0, c), scale(c), &z(0, col), m);
  }
  void factor(const RowMatrix& j) {
    using Sized = void (OrthogonalFactor::*)(const RowMatrix&);
    // The SQP's and active-set solvers' sizes (negative ZV, ZVD, EI, SI and FS designs).
    constexpr std::array<std::pair<Eigen::Index, Sized>, 5> kSized{
        {{5, &OrthogonalFactor::factor_sized<5>},
         {7, &OrthogonalFactor::factor_sized<7>},
         {9, &OrthogonalFactor::factor_sized<9>},
         {11, &OrthogonalFactor::factor_sized<11>},
         {13, &OrthogonalFactor::factor_sized<13>}}};
    for (const auto& [cols, sized] : kSized)
      if (j.cols() == cols) return (this->*sized)(j);
    factor_sized<0>(j);
  }
  // out = Q_1 w = Q [w; 0] (w: k entries).
  void q1(const Eigen::VectorXd& w, Eigen::VectorXd& out) const {
    out.setZero(m);
    out.head(k) = w;
    for (Eigen::Index c = k - 1; c >= 0; --c) reflect<0>(&v(0, c), scale(c), out.data(), m);
  }
  // out = Q_1^T y (k entries): the first k of Q^T y, the first reflection first.
  void q1t(const Eigen::VectorXd& y, Eigen::VectorXd& out, Eigen::VectorXd& work) const {
    work = y;
    for (Eigen::Index c = 0; c < k; ++c) reflect<0>(&v(0, c), scale(c), work.data(), m);
    out = work.head(k);
  }
};

// y with (J J^T) y = rhs, by Cholesky of the small k x k Gram matrix of the rows J (k x m,
// k < m), into `y`; false when that is not positive definite (J rank-deficient) or y is not
// finite.
bool gram_solve(const RowMatrix& j, const Eigen::VectorXd& rhs, Eigen::VectorXd& y) {
  // Kept per thread (reallocated only when the row count changes): this runs several times
  // per step of the active-set solver.
  thread_local Eigen::MatrixXd gram;
  thread_local Eigen::LLT<Eigen::MatrixXd> llt;
  gram.noalias() = j * j.transpose();
  llt.compute(gram);
  if (llt.info() != Eigen::Success) return false;
  y = llt.solve(rhs);
  return y.allFinite();
}

// The minimum-norm solution of J v = rhs: v = J^T (J J^T)^-1 rhs, or by complete orthogonal
// decomposition of J when the Gram matrix fails; into `v` (kept by the restore and the
// descent's return onto the rows, which take it at every step).
void min_norm_solve(const RowMatrix& j, const Eigen::VectorXd& rhs, Eigen::VectorXd& v) {
  thread_local Eigen::VectorXd y;
  if (gram_solve(j, rhs, y)) {
    v.noalias() = j.transpose() * y;
    return;
  }
  v = j.completeOrthogonalDecomposition().solve(rhs);
}

Eigen::VectorXd min_norm_solve(const RowMatrix& j, const Eigen::VectorXd& rhs) {
  Eigen::VectorXd v;
  min_norm_solve(j, rhs, v);
  return v;
}

// The minimum-norm Newton step onto the rows, min_norm_solve(j, -g), into `out` without the
// temporary -g: the solve of g negated (exactly the same values, the solves being linear and
// floating point symmetric in sign).
void min_norm_step(const RowMatrix& j, const Eigen::VectorXd& g, Eigen::VectorXd& out) {
  min_norm_solve(j, g, out);
  out = -out;
}

// The least-squares multipliers of min tau_n on the rows: mu minimising |grad_f + J^T mu|,
// i.e. (J J^T) mu = -J grad_f, or by complete orthogonal decomposition of J^T when the Gram
// matrix fails.
Eigen::VectorXd least_squares_multipliers(const RowMatrix& j, const Eigen::VectorXd& grad_f) {
  Eigen::VectorXd mu;
  if (gram_solve(j, -(j * grad_f), mu)) return mu;
  return j.transpose().completeOrthogonalDecomposition().solve(-grad_f);
}

// The rows of `problem` (its equalities' equations, then at_level, then partial_sums).
ActiveRows rows_of(const ActiveSetProblem& problem, double zeta) {
  ActiveRows ar;
  ar.p = &problem;
  ar.zeta = zeta;
  ar.n = problem.equalities.impulses;
  ar.m = unknown_count(problem.equalities);
  ar.ke = equation_count(problem.equalities);
  ar.kl = problem.at_level.size();
  ar.kp = problem.partial_sums.size();
  ar.level_vectors = vector_problem(ar.n, problem.at_level);
  return ar;
}

// The partial-sum rows of an active-set problem: each bound a valid partial sum.
void check_partial_sums(const char* where, const ActiveSetProblem& problem) {
  for (const ActivePartialSum& b : problem.partial_sums) {
    if (!(b.last + 1 < problem.equalities.impulses))
      fail_input(where, "partial_sums.last = " + std::to_string(b.last) + " must be < " +
                            std::to_string(problem.equalities.impulses - 1));
    if (!(b.sign == 1.0 || b.sign == -1.0))
      fail_input(where, "partial_sums.sign = " + format_number(b.sign) + " must be +1 or -1");
    require_positive(where, "partial_sums.bound", b.bound);
  }
}

}  // namespace

Expected<ActiveSetSolution> solve_min_length_active(const ActiveSetProblem& problem,
                                                    double frequency_hz, double zeta,
                                                    const SquareState& start) {
  constexpr const char* kWhere = "shaping::solve_min_length_active";
  const SquareProblem& eqp = problem.equalities;
  check_free_amplitude_problem(kWhere, frequency_hz, zeta, eqp, problem.at_level, "at_level");
  check_free_amplitude_problem(kWhere, frequency_hz, zeta, eqp, problem.watch, "watch");
  check_partial_sums(kWhere, problem);
  require_in_range(kWhere, "max_iterations", problem.max_iterations, 1, true, 1000, true);
  require_in_range(kWhere, "restore_steps", problem.restore_steps, 0, true, 1000, true);

  ActiveRows ar = rows_of(problem, zeta);
  const auto m = static_cast<Eigen::Index>(ar.m);
  const auto k = static_cast<Eigen::Index>(ar.rows());
  if (k >= m)
    fail_input(kWhere, "the active set has " + std::to_string(ar.rows()) + " rows for " +
                           std::to_string(ar.m) + " unknowns; minimum length needs fewer");
  const std::vector<double> packed = pack_state(eqp, start, frequency_hz);
  Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(packed.data(), m);
  const auto last = static_cast<Eigen::Index>(2 * ar.n - 2);  // tau_n's column
  const SquareProblem watch_vectors = vector_problem(ar.n, problem.watch);
  Eigen::Array<bool, Eigen::Dynamic, 1> watched(static_cast<Eigen::Index>(problem.watch.size()));
  if (watched.size() > 0) {
    Eigen::VectorXd at_start(watched.size());
    limit_rows(watch_vectors, problem.watch, zeta, x.data(), at_start.data(), nullptr);
    watched = at_start.array() <= 0.0;
  }
  Eigen::VectorXd grad_f = Eigen::VectorXd::Zero(m);
  grad_f(last) = 1.0;

  ActiveSetSolution sol;
  Eigen::VectorXd g, gp;
  RowMatrix jac, jp;
  // Onto the constraints: minimum-norm Newton steps (the point moves as little as it can),
  // backtracking on |g| (far from the manifold a full step can overshoot); then the
  // multipliers by least squares of grad f + J^T mu = 0.
  Eigen::VectorXd mu;
  // (The rows backtrack() accepts are those of the new point: evaluated once.) Without KKT
  // Newton to follow (newton_off_rows = false) the restore also gives up once it crawls: two
  // steps in a row cut to 1/8 or less that lower |g| by under 10 % (the bench grid and a
  // 330-design scan keep every fast answer with this rule, and I 0.2 / zeta 0 / V 0.03 saves
  // about 110 row evaluations); one crawling step alone can precede a fast approach (an
  // off-grid design went to SLSQP when one was enough).
  Eigen::VectorXd restore_step, onto_step;  // the restore's and onto's steps (kept)
  auto restore = [&](int steps) -> bool {
    ar.eval(x, g, jac);
    ++sol.jacobian_evaluations;
    int crawling = 0;
    for (int it = 0; it < steps; ++it) {
      if (!g.allFinite()) return false;
      // On to 1e-13, the reduced Newton loop's test below: a restore that stopped at 1e-10 left
      // a point already on the rows (a settled SQP answer, 1e-11 off) a reduced Newton step,
      // with a Hessian and an eigensolver, for the last digits a restore step takes (a limited
      // negative ZVD design 7 % less time; SI's table gained three nodes).
      if (g.lpNorm<Eigen::Infinity>() < 1e-13) break;
      min_norm_step(jac, g, restore_step);
      if (!restore_step.allFinite()) return false;
      const double norm0 = g.norm();
      const double lambda = ar.backtrack(x, restore_step, norm0, gp, jp, sol.jacobian_evaluations);
      if (lambda == 0.0) break;  // no descent: leave the rest to KKT Newton
      x += lambda * restore_step;
      g = gp;
      jac = jp;
      crawling = crawled(lambda, norm0, g.norm()) ? crawling + 1 : 0;
      if (!problem.newton_off_rows && crawling >= 2) break;
    }
    mu = least_squares_multipliers(jac, grad_f);
    return g.allFinite() && mu.allFinite();
  };
  // At most 20 steps here (restore_steps): far from the manifold the steps crawl (|g| falling
  // by a few per cent), and KKT Newton gets there faster than more of them would. (12 lost one
  // bench-grid SI design, 8 three of an off-grid scan of 354 SI and FS designs.)
  if (!restore(std::min(problem.max_iterations, problem.restore_steps)))
    return no_solution("the constraints are not finite or singular at the start");
  const Eigen::VectorXd restored = x, restored_mu = mu, restored_g = g;
  const RowMatrix restored_jac = jac;

  // Reduced-gradient Newton on the manifold g = 0 (a feasible-path method): at a point on it,
  // the step is Newton's in the tangent space Z (null space of J) on the Lagrangian, whose
  // Hessian carries the rows' curvature, its eigenvalues taken by magnitude (floored) so the
  // step descends where the reduced Hessian is indefinite; the trial point is brought back
  // onto the rows by minimum-norm Newton and kept when tau_n falls (Armijo), or, once the
  // reduced gradient is small, when the restore converges (tau_n's change is then below its
  // rounding). Monotone in tau_n on the manifold: from a far start it descends instead of
  // trading the KKT residual's two parts against each other.
  Eigen::MatrixXd hs(m, m);
  auto lagrangian_hessian = [&] { ar.hessian(x, mu, hs); };
  // Minimum-norm Newton from xt onto the rows (gt, jt its rows on return): true when
  // |g| <= 1e-13 within 8 steps; false as soon as a step fails to halve |g| (Newton that close
  // to the manifold converges quadratically; a slower one means the trial point is too far
  // out, and a shorter step is cheaper than more restore steps). Fourfold, as first chosen,
  // refused trial points the restore would have reached (the tangent steps of curved rows
  // shrank to a few hundredths): the bench SI grid's median design took 8 % more
  // instructions; 0.7 took 2 % more than 0.5.
  auto onto = [&](Eigen::VectorXd& xt, Eigen::VectorXd& gt, RowMatrix& jt) {
    double previous = std::numeric_limits<double>::infinity();
    for (int s = 0;; ++s) {
      ar.eval(xt, gt, jt);
      ++sol.jacobian_evaluations;
      if (!gt.allFinite()) return false;
      const double norm = gt.lpNorm<Eigen::Infinity>();
      if (norm <= 1e-13) return true;
      if (s >= 8 || norm > 0.5 * previous) return false;
      previous = norm;
      min_norm_step(jt, gt, onto_step);
      if (!onto_step.allFinite()) return false;
      xt += onto_step;
    }
  };
  // Longest tangent step (packed unknowns): halved with each shortened step, doubled back
  // towards kMaxStep after a full one.
  constexpr double kMaxStep = 0.5;
  double radius = kMaxStep;
  Eigen::VectorXd stat = grad_f + jac.transpose() * mu;
  bool converged = false;
  const bool feasible = g.lpNorm<Eigen::Infinity>() <= 1e-10;
  // The watched limits (problem.watch): those within their level at the start; the first to
  // rise above it at a descent step blocks.
  auto check_watch = [&] {
    if (!watched.any()) return;
    Eigen::VectorXd now(watched.size());
    limit_rows(watch_vectors, problem.watch, zeta, x.data(), now.data(), nullptr);
    for (Eigen::Index j = 0; j < now.size() && sol.blocked < 0; ++j)
      if (watched(j) && now(j) > 0.0) sol.blocked = static_cast<int>(j);
  };
  // The step's factorisations, their work space kept from step to step.
  OrthogonalFactor qr;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m - k);
  for (int it = 0; it < problem.max_iterations && feasible && sol.blocked < 0; ++it) {
    if (g.lpNorm<Eigen::Infinity>() <= 1e-13 && stat.lpNorm<Eigen::Infinity>() <= 1e-11) {
      converged = true;
      break;
    }
    qr.factor(jac);
    const Eigen::MatrixXd& z = qr.z;
    lagrangian_hessian();
    const Eigen::MatrixXd hr = z.transpose() * hs * z;
    es.compute(hr);
    if (es.info() != Eigen::Success) break;
    Eigen::VectorXd lam = es.eigenvalues().cwiseAbs();
    const double floor = std::max(1e-8 * lam.maxCoeff(), 1e-12);
    lam = lam.cwiseMax(floor);
    const Eigen::VectorXd gr = z.transpose() * grad_f;
    const Eigen::VectorXd dz =
        -(es.eigenvectors() * (es.eigenvectors().transpose() * gr).cwiseQuotient(lam));
    Eigen::VectorXd d = z * dz;
    // The remainder left on the rows (|g| <= 1e-13 after the first restore unless it stalled, and
    // after a step's) is corrected with it.
    d += min_norm_solve(jac, -g);
    if (!d.allFinite()) break;
    if (d.norm() > radius) d *= radius / d.norm();
    const double slope = gr.dot(dz);  // < 0: a descent direction in the tangent space
    const bool local = stat.lpNorm<Eigen::Infinity>() <= 1e-6;
    bool improved = false;
    for (double alpha = 1.0; alpha > 1e-4 && !improved; alpha *= 0.5) {
      Eigen::VectorXd xt = x + alpha * d;
      if (!onto(xt, gp, jp)) continue;
      if (xt(last) <= x(last) + 1e-4 * alpha * slope || (local && alpha == 1.0)) {
        radius = alpha == 1.0 ? std::min(kMaxStep, 2.0 * radius) : alpha * d.norm();
        x = xt;
        g = gp;
        jac = jp;
        improved = true;
      }
    }
    if (!improved) break;
    mu = least_squares_multipliers(jac, grad_f);
    stat = grad_f + jac.transpose() * mu;
    check_watch();
  }
  // Off the manifold (the restore stalled) or where the descent stopped short: Newton on the
  // KKT conditions from the restored start, backtracked on the KKT residual, which needs no
  // feasible point (it also walks onto the rows).
  if (!converged && sol.blocked < 0 &&
      (feasible ? problem.newton_after_descent : problem.newton_off_rows)) {
    x = restored;
    mu = restored_mu;
    g = restored_g;
    jac = restored_jac;
    auto kkt_residual = [&](const Eigen::VectorXd& gv, const RowMatrix& jv,
                            const Eigen::VectorXd& mv) {
      Eigen::VectorXd r(m + k);
      r.head(m) = grad_f + jv.transpose() * mv;
      r.tail(k) = gv;
      return r;
    };
    Eigen::VectorXd res = kkt_residual(g, jac, mu);
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(m + k, m + k);
    int restarts = 0, crawling = 0;
    for (int it = 0; it < problem.max_iterations && !converged; ++it) {
      if (res.tail(k).lpNorm<Eigen::Infinity>() <= 1e-13 &&
          res.head(m).lpNorm<Eigen::Infinity>() <= 1e-11) {
        converged = true;
        break;
      }
      lagrangian_hessian();
      kkt.topLeftCorner(m, m) = hs;
      kkt.topRightCorner(m, k) = jac.transpose();
      kkt.bottomLeftCorner(k, m) = jac;
      kkt.bottomRightCorner(k, k).setZero();
      // The Newton step, backtracked on |KKT residual|. Far from the optimum the Hessian of the
      // Lagrangian (with least-squares multipliers) can be indefinite and the step useless: then
      // delta I is added to it (Levenberg), the step in the unknowns held to kMaxStep.
      const double norm0 = res.norm();
      bool improved = false;
      for (double delta = 0.0; delta < 1e4 && !improved;
           delta = delta == 0.0 ? 1e-2 : 4.0 * delta) {
        kkt.topLeftCorner(m, m) = hs;
        kkt.topLeftCorner(m, m).diagonal().array() += delta;
        const Eigen::VectorXd step = kkt.partialPivLu().solve(-res);
        if (!step.allFinite()) continue;
        if (delta > 0.0 && step.head(m).norm() > kMaxStep) continue;
        for (double lambda = 1.0; lambda > 1e-3; lambda *= 0.5) {
          const Eigen::VectorXd xt = x + lambda * step.head(m);
          const Eigen::VectorXd mt = mu + lambda * step.tail(k);
          ar.eval(xt, gp, jp);
          ++sol.jacobian_evaluations;
          const Eigen::VectorXd rt = kkt_residual(gp, jp, mt);
          if (rt.allFinite() && rt.norm() < norm0) {
            x = xt;
            mu = mt;
            g = gp;
            jac = jp;
            res = rt;
            improved = true;
            break;
          }
        }
      }
      ++sol.iterations;
      crawling = improved && res.norm() > 0.9 * norm0 ? crawling + 1 : 0;
      if (problem.quit_when_crawling && crawling >= 3) break;
      // A stalled line search: back onto the constraints, fresh multipliers, go on (a few
      // times at most).
      if (!improved && (++restarts > 2 || !restore(10))) break;
      if (!improved) res = kkt_residual(g, jac, mu);
    }
    g = res.tail(k);
    stat = res.head(m);
  }
  sol.max_equation_error = g.lpNorm<Eigen::Infinity>();
  sol.max_stationarity = stat.lpNorm<Eigen::Infinity>();
  if (!feasible && !problem.newton_off_rows)
    return no_solution("the restore onto the rows stalled at constraint error " +
                       format_number(sol.max_equation_error) +
                       " (newton_off_rows = false: no KKT Newton from there)");
  if (!converged && sol.blocked < 0 &&
      !(sol.max_equation_error <= 1e-12 && sol.max_stationarity <= 1e-9))
    return no_solution("KKT Newton did not converge (constraint error " +
                       format_number(sol.max_equation_error) + ", stationarity " +
                       format_number(sol.max_stationarity) + ")");
  sol.objective = x(last);
  sol.multipliers.assign(mu.data(), mu.data() + k);
  sol.state = unpack_state(eqp, std::vector<double>(x.data(), x.data() + m), frequency_hz);
  return sol;
}

Expected<ActiveSetSolution> solve_active_set(const ActiveSetProblem& problem, double frequency_hz,
                                             double zeta, const SquareState& start) {
  constexpr const char* kWhere = "shaping::solve_active_set";
  const SquareProblem& eqp = problem.equalities;
  check_free_amplitude_problem(kWhere, frequency_hz, zeta, eqp, problem.at_level, "at_level");
  check_partial_sums(kWhere, problem);
  require_in_range(kWhere, "max_iterations", problem.max_iterations, 1, true, 1000, true);
  const std::size_t rows =
      equation_count(eqp) + problem.at_level.size() + problem.partial_sums.size();
  const std::size_t unknowns = unknown_count(eqp);
  if (rows > unknowns)
    fail_input(kWhere, "the active set has " + std::to_string(rows) + " rows for " +
                           std::to_string(unknowns) + " unknowns; at most as many are solvable");
  if (rows < unknowns) return solve_min_length_active(problem, frequency_hz, zeta, start);

  ActiveRows ar = rows_of(problem, zeta);
  const auto m = static_cast<Eigen::Index>(unknowns);
  const std::vector<double> packed = pack_state(eqp, start, frequency_hz);
  Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(packed.data(), m);
  Eigen::VectorXd g, gp;
  RowMatrix jac, jp;
  ActiveSetSolution sol;
  // Newton on the square system, backtracking on |g|.
  int crawling = 0;
  for (int it = 0;; ++it) {
    ar.eval(x, g, jac);
    ++sol.jacobian_evaluations;
    if (!g.allFinite() || !jac.allFinite())
      return no_solution("the active rows are not finite at the point");
    if (g.lpNorm<Eigen::Infinity>() <= 1e-13 || it >= problem.max_iterations) break;
    const Eigen::VectorXd step = jac.partialPivLu().solve(-g);
    if (!step.allFinite()) return no_solution("the active rows' Jacobian is singular");
    const double norm0 = g.norm();
    const double lambda = ar.backtrack(x, step, norm0, gp, jp, sol.jacobian_evaluations);
    if (lambda == 0.0) break;
    x += lambda * step;
    ++sol.iterations;
    crawling = crawled(lambda, norm0, gp.norm()) ? crawling + 1 : 0;
    if (problem.quit_when_crawling && crawling >= 2) break;
  }
  sol.max_equation_error = g.lpNorm<Eigen::Infinity>();
  if (!(sol.max_equation_error <= 1e-12))
    return no_solution("Newton on the vertex did not converge (constraint error " +
                       format_number(sol.max_equation_error) + ")");
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(jac.transpose());
  if (!lu.isInvertible()) return no_solution("the active rows' Jacobian is singular at the vertex");
  Eigen::VectorXd grad_f = Eigen::VectorXd::Zero(m);
  grad_f(static_cast<Eigen::Index>(2 * ar.n - 2)) = 1.0;  // tau_n's column
  const Eigen::VectorXd mu = lu.solve(-grad_f);
  sol.max_stationarity = (grad_f + jac.transpose() * mu).lpNorm<Eigen::Infinity>();
  sol.objective = x(static_cast<Eigen::Index>(2 * ar.n - 2));
  sol.multipliers.assign(mu.data(), mu.data() + m);
  sol.state = unpack_state(eqp, std::vector<double>(x.data(), x.data() + m), frequency_hz);
  return sol;
}

Expected<SqpSolution> solve_min_length_sqp(const ConstrainedProblem& problem, double frequency_hz,
                                           double zeta, const SquareState& start,
                                           int max_iterations,
                                           const std::vector<SquareState>& known) {
  constexpr const char* kWhere = "shaping::solve_min_length_sqp";
  const SquareProblem& eqp = problem.equalities;
  check_free_amplitude_problem(kWhere, frequency_hz, zeta, eqp, problem.limits, "limits");
  if (problem.peak) require_positive(kWhere, "peak", *problem.peak);
  if (problem.objective != Objective::kMinLength)
    fail_input(kWhere, "objective must be kMinLength (least squares has its own solver)");
  require_in_range(kWhere, "max_iterations", max_iterations, 1, true, 1000, true);
  const Evaluator ev = evaluator_of(kWhere, problem, frequency_hz, zeta, start);
  const Bounds bounds = bounds_of(ev);
  const auto m = static_cast<Eigen::Index>(ev.variables());
  const auto last = static_cast<Eigen::Index>(2 * ev.n - 2);  // tau_n's column
  const auto ke = static_cast<Eigen::Index>(ev.equalities);
  const auto kl = static_cast<Eigen::Index>(problem.limits.size());
  if (ke >= m)
    fail_input(kWhere, "the problem has " + std::to_string(ke) + " equality constraints for " +
                           std::to_string(m) + " unknowns; minimum length needs fewer");
  std::vector<Eigen::VectorXd> known_x;  // the known points, packed
  for (const SquareState& k : known) {
    const std::vector<double> z = pack_state(eqp, k, frequency_hz);
    known_x.emplace_back(Eigen::Map<const Eigen::VectorXd>(z.data(), m));
  }
  // Near a known point (within 0.3 in the packed unknowns, at any violation): in its basin, where
  // the iteration would end; checked before each iteration, so a start that begins that near is
  // not run at all. Over 4200 random limited requests (seeds 1 to 14) one answer changed, by
  // 0.003 % (a neighbouring optimum); at 0.4 three of 2700 did (up to 1.6 %). The earlier 0.05,
  // held only below an L1 violation of 0.5, changed none but let most second starts run 4 to 8
  // iterations: the bench grid's median limited negative EI design takes half the instructions at
  // 0.3.
  constexpr double kKnownDistance = 0.3;
  // Near the constraints (L1 violation below 0.2) and longer than the shortest known point for
  // three iterations in a row: a start that is not winning (the limited negative EI's second
  // starts crawl like this for up to 18 iterations before they stall; over 1200 random
  // requests no answer changed, nor at 0.5).
  constexpr int kNoShorterIterations = 3;
  constexpr double kNoShorterViolation = 0.2;
  double shortest_known = std::numeric_limits<double>::infinity();
  for (const Eigen::VectorXd& k : known_x) shortest_known = std::min(shortest_known, k(last));
  int no_shorter = 0;
  Eigen::VectorXd x(m);
  for (Eigen::Index i = 0; i < m; ++i)
    x(i) = std::clamp(ev.fixed[static_cast<std::size_t>(i)], bounds.lo[static_cast<std::size_t>(i)],
                      bounds.hi[static_cast<std::size_t>(i)]);
  SqpSolution out;
  // The finite inequality rows of all_constraints (bounds of -inf are no rows).
  auto finite_rows = [](const AllConstraints& a, std::vector<Eigen::Index>& out_rows) {
    out_rows.clear();
    for (Eigen::Index i = 0; i < a.ineq.size(); ++i)
      if (std::isfinite(a.ineq(i))) out_rows.push_back(i);
  };
  auto violation_sum = [&](const AllConstraints& a) {
    double v = a.eq.lpNorm<1>();
    for (Eigen::Index i = 0; i < a.ineq.size(); ++i)
      if (std::isfinite(a.ineq(i))) v += std::max(0.0, a.ineq(i));
    return v;
  };
  // A start near a known point ends before its rows are set up and evaluated (the loop checks
  // each iterate the same way).
  auto near_known = [&] {
    for (const Eigen::VectorXd& k : known_x)
      if ((x - k).lpNorm<Eigen::Infinity>() < kKnownDistance) return true;
    return false;
  };
  if (near_known()) return no_solution("reaches a known point");
  // The rows whose curvature the Lagrangian carries (the equalities and the limits, in
  // ActiveRows' order and form); partial sums, ordered times and bounds are linear.
  ActiveSetProblem curved;
  curved.equalities = eqp;
  curved.at_level = problem.limits;
  ActiveRows ar = rows_of(curved, zeta);

  AllConstraints at = all_constraints(ev, x, bounds);
  AllConstraints trial, corrected;  // the line search's points (storage kept; swapped into at)
  ++out.evaluations;
  Eigen::VectorXd curved_mu = Eigen::VectorXd::Zero(ke + kl);
  Eigen::MatrixXd w(m, m);
  Eigen::VectorXd grad_f = Eigen::VectorXd::Zero(m);
  grad_f(last) = 1.0;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m);
  double rho = 1.0;
  // The longest step in the packed unknowns: a limit at a high mode r turns its phasor by
  // r times a time step, and the linearisation holds only so far (0.5 lost the report's
  // 7 Hz example and settled fewer random requests than 0.25).
  constexpr double kMaxStep = 0.25;
  OrthogonalFactor qr;
  const Eigen::MatrixXd& z = qr.z;
  const Eigen::MatrixXd& r_e = qr.r;
  std::vector<Eigen::Index> held_rows;  // the inequalities (rows of `at`) the last QP held
  // Each iteration's matrices, kept from one to the next (Eigen reallocates only when a size
  // changes): their allocation was a tenth of an iteration.
  std::vector<Eigen::Index> rows;
  RowMatrix held, j_rows_i;
  Eigen::MatrixXd wz, hz, az, h_r, ci;
  Eigen::VectorXd held_c, d_p1, d_p, di, g_r, d, lambda, rest, nu, wd, xt, y_k, q_work;
  Eigen::LLT<Eigen::MatrixXd> llt(m - ke);
  double radius = kMaxStep;
  int crawling = 0;
  std::vector<double> violations;  // violation_sum at each iterate
  // The last iterate that was nearly converged (its step and violation below these): the
  // answer when a later iteration fails (a step off such a point can crawl where the reduced
  // Hessian is nearly singular); the caller settles and verifies it.
  constexpr double kNearStep = 1e-3, kNearViolation = 1e-6;
  // (kept lazily: the point, its violation and the subproblem's active rows)
  Eigen::VectorXd near_x;
  std::vector<Eigen::Index> near_rows, qp_rows;  // qp_rows: the last QP's active rows of `at`
  double near_violation = 0.0;
  bool near = false;
  // The active inequalities `active_rows` (rows of all_constraints) into out's limits and
  // partial sums, in all_constraints' order.
  auto set_active = [&](const std::vector<Eigen::Index>& active_rows) {
    out.active_limits.clear();
    out.active_sums.clear();
    for (const Eigen::Index row : active_rows) {
      if (row < kl) {
        out.active_limits.push_back(static_cast<std::size_t>(row));
      } else if (problem.peak && row < kl + 2 * static_cast<Eigen::Index>(ev.n - 1)) {
        const Eigen::Index j = (row - kl) / 2;
        out.active_sums.push_back(
            {static_cast<std::size_t>(j), (row - kl) % 2 == 0 ? 1.0 : -1.0, *problem.peak});
      }
    }
  };
  auto answer = [&](const Eigen::VectorXd& at_x, const std::vector<Eigen::Index>& active_rows,
                    double max_violation) {
    set_active(active_rows);
    out.state = unpack_state(eqp, ev.full(at_x.data()), frequency_hz);
    out.objective = at_x(last);
    out.max_violation = max_violation;
    return out;
  };
  auto near_answer = [&] { return answer(near_x, near_rows, near_violation); };
  for (int it = 0; it < max_iterations; ++it) {
    if (near_known()) return no_solution("reaches a known point");
    ++out.iterations;
    // The Lagrangian's Hessian W at x (none before the first multipliers).
    if (it == 0) {
      w.setZero();
    } else {
      ar.hessian(x, curved_mu, w);
    }
    // The equalities eliminated: d = d_p + Z y, with d_p their minimum-norm step
    // (J_E d_p = -c_E) and Z an orthonormal basis of J_E's null space (QR of J_E^T = Q R).
    qr.factor(at.jeq);
    const double r_max = ke > 0 ? r_e.diagonal().cwiseAbs().maxCoeff() : 1.0;
    if (ke > 0 && !(r_e.diagonal().cwiseAbs().minCoeff() > 1e-12 * r_max))
      return no_solution("the equalities' Jacobian is rank deficient at the point");
    y_k = r_e.transpose().triangularView<Eigen::Lower>().solve(-at.eq);
    qr.q1(y_k, d_p1);
    // The reduced model, convex: Z^T W Z plus sigma times the squares of the inequalities the
    // last subproblem held (which leaves the curvature on their common null space, the one an
    // optimum's convergence rests on, untouched), sigma raised tenfold from 0 until it is
    // positive definite; past 1e4, its eigenvalues by magnitude, floored. The identity before
    // the first multipliers.
    finite_rows(at, rows);
    held.resize(static_cast<Eigen::Index>(held_rows.size()), m);
    held_c.resize(held.rows());
    for (std::size_t r = 0; r < held_rows.size(); ++r) {
      held.row(static_cast<Eigen::Index>(r)) = at.jineq.row(held_rows[r]);
      held_c(static_cast<Eigen::Index>(r)) = at.ineq(held_rows[r]);
    }
    wz = w.lazyProduct(z);  // small: no blocked products
    hz = z.transpose().lazyProduct(wz);
    az = held.lazyProduct(z);
    double sigma = 0.0;
    bool convex = false;
    if (it == 0) {
      h_r = Eigen::MatrixXd::Identity(m - ke, m - ke);
      convex = true;
    }
    for (; !convex && sigma <= 1e4; sigma = sigma == 0.0 ? 1.0 : 10.0 * sigma) {
      h_r = hz;
      h_r.noalias() += sigma * az.transpose() * az;
      llt.compute(h_r);
      if (llt.info() == Eigen::Success &&
          llt.matrixLLT().diagonal().minCoeff() > 1e-6 * std::sqrt(h_r.diagonal().maxCoeff())) {
        convex = true;
        break;
      }
    }
    if (!convex) {
      sigma = 0.0;
      es.compute(hz);
      if (es.info() != Eigen::Success) return no_solution("the reduced Hessian has no eigenvalues");
      Eigen::VectorXd lam = es.eigenvalues().cwiseAbs();
      lam = lam.cwiseMax(std::max(1e-3 * lam.maxCoeff(), 1e-6));
      h_r = es.eigenvectors() * lam.asDiagonal() * es.eigenvectors().transpose();
    }
    // The subproblem with the linearisations relaxed by theta (the equalities' and the violated
    // inequalities' residuals scaled by it): at theta = 1 the SQP step; where that is
    // inconsistent (far from the constraints the linearised limits and partial sums can
    // contradict each other), theta halved up to five times (Powell's relaxation: d = 0 meets
    // the constraints at theta = 0).
    j_rows_i.resize(static_cast<Eigen::Index>(rows.size()), m);
    for (std::size_t r = 0; r < rows.size(); ++r)
      j_rows_i.row(static_cast<Eigen::Index>(r)) = at.jineq.row(rows[r]);
    ci = j_rows_i.lazyProduct(z);
    di.resize(static_cast<Eigen::Index>(rows.size()));
    double theta = 1.0;
    std::optional<DenseQpSolution> qp;
    std::string inconsistent;
    for (int relax = 0; relax < 6; ++relax) {
      d_p = theta * d_p1;
      // Matrix-vector products of these sizes (11 unknowns) lazily, without the blocked kernels.
      wd = grad_f;
      wd.noalias() += w.lazyProduct(d_p);
      g_r.noalias() = z.transpose().lazyProduct(wd);
      if (sigma != 0.0) g_r.noalias() += sigma * az.transpose() * (held * d_p + held_c);
      for (std::size_t r = 0; r < rows.size(); ++r) {
        const double c = at.ineq(rows[r]);
        di(static_cast<Eigen::Index>(r)) =
            -(c > 0.0 ? theta * c : c) - at.jineq.row(rows[r]).dot(d_p);
      }
      auto sub = solve_dense_qp(h_r, g_r, Eigen::MatrixXd(0, m - ke), Eigen::VectorXd(0), ci, di);
      if (sub) {
        qp = std::move(*sub);
        break;
      }
      inconsistent = sub.error().reason;
      theta *= 0.5;
    }
    if (!qp) return no_solution("the quadratic subproblem: " + inconsistent);
    qp_rows.clear();
    for (const Eigen::Index r : qp->active) qp_rows.push_back(rows[static_cast<std::size_t>(r)]);
    d = d_p;
    d.noalias() += z.lazyProduct(qp->x);
    // Multipliers in all_constraints' order (the rows dropped have none), and the equalities'
    // from stationarity of the full model, J_E^T nu = -(W d + grad f + sigma A^T (A d + c_A)
    // + J_I^T lambda), J_E^T = Q_1 R.
    lambda.setZero(at.ineq.size());
    for (std::size_t r = 0; r < rows.size(); ++r)
      lambda(rows[r]) = qp->ineq_multipliers(static_cast<Eigen::Index>(r));
    rest = grad_f;
    rest.noalias() += w.lazyProduct(d);
    if (sigma != 0.0) rest.noalias() += sigma * held.transpose() * (held * d + held_c);
    for (const Eigen::Index r : rows)  // lambda is zero off the finite rows
      if (lambda(r) != 0.0) rest += lambda(r) * at.jineq.row(r).transpose();
    qr.q1t(rest, y_k, q_work);
    nu.noalias() = -r_e.triangularView<Eigen::Upper>().solve(y_k);
    const double viol = violation_sum(at);
    no_shorter = viol < kNoShorterViolation && x(last) > shortest_known ? no_shorter + 1 : 0;
    if (no_shorter >= kNoShorterIterations) return no_solution("no shorter than a known point");
    const double step_size = d.lpNorm<Eigen::Infinity>();
    // A violation above 1e-6 that four steps have not cut by 10 %: the iteration has stalled
    // off the constraints (where it converges, the violation falls faster than that).
    violations.push_back(viol);
    if (it >= 4 && viol > 1e-6 && viol > 0.9 * violations[static_cast<std::size_t>(it - 4)]) {
      if (near) return near_answer();
      return no_solution("SQP stalled at violation " + format_number(viol));
    }
    // The run's answer at x (converged), and x kept as the nearly converged fallback.
    auto converged = [&] { return answer(x, qp_rows, std::max(0.0, violation(at))); };
    auto keep_near = [&] {
      near_x = x;
      near_rows = qp_rows;
      near_violation = std::max(0.0, violation(at));
      near = true;
    };
    if (step_size <= 1e-9 && violation(at) <= 1e-10) return converged();
    if (step_size <= kNearStep && violation(at) <= kNearViolation) keep_near();
    rho = std::max(
        rho, 1.5 * std::max(nu.lpNorm<Eigen::Infinity>(), lambda.lpNorm<Eigen::Infinity>()) + 1e-3);
    // The step held to `radius` (kMaxStep, halved to what the last line search took when it
    // cut the step, doubled back after a full one).
    const double held_to = step_size > radius ? radius / step_size : 1.0;
    d *= held_to;
    const double merit0 = x(last) + rho * viol;
    const double slope = grad_f.dot(d) - rho * theta * viol * held_to;
    bool accepted = false;
    double taken = 0.0;
    for (double alpha = 1.0; alpha > 1e-6 && !accepted; alpha *= 0.5) {
      xt = x + alpha * d;
      all_constraints(ev, xt, bounds, trial);
      ++out.evaluations;
      auto merit = [&](const Eigen::VectorXd& xv, const AllConstraints& a) {
        return xv(last) + rho * violation_sum(a);
      };
      bool ok = merit(xt, trial) <= merit0 + 1e-4 * alpha * slope;
      if (!ok && alpha == 1.0) {
        // Second-order correction: the full step brought back onto the constraints the QP
        // held (minimum norm), against the curvature the linearisation left out.
        const auto ka = ke + static_cast<Eigen::Index>(qp->active.size());
        RowMatrix ja(ka, m);
        Eigen::VectorXd ga(ka);
        ja.topRows(ke) = trial.jeq;
        ga.head(ke) = trial.eq;
        for (std::size_t r = 0; r < qp->active.size(); ++r) {
          const Eigen::Index row = rows[static_cast<std::size_t>(qp->active[r])];
          ja.row(ke + static_cast<Eigen::Index>(r)) = trial.jineq.row(row);
          ga(ke + static_cast<Eigen::Index>(r)) = trial.ineq(row);
        }
        Eigen::VectorXd corr;
        min_norm_solve(ja, -ga, corr);
        if (corr.allFinite()) {
          const Eigen::VectorXd xc = xt + corr;
          all_constraints(ev, xc, bounds, corrected);
          ++out.evaluations;
          if (merit(xc, corrected) <= merit0 + 1e-4 * slope) {
            xt = xc;
            std::swap(trial, corrected);
            ok = true;
          }
        }
      }
      if (ok) {
        x = xt;
        std::swap(at, trial);
        accepted = true;
        taken = alpha;
      }
    }
    if (!accepted) {
      if (near) return near_answer();
      return no_solution("the line search on the merit function failed");
    }
    radius = taken == 1.0 ? std::min(kMaxStep, 2.0 * radius) : taken * d.lpNorm<Eigen::Infinity>();
    // A line search that keeps cutting the step to 1/16 or less makes no headway (the model is
    // poor there): given up after three in a row.
    crawling = taken <= 1.0 / 16 ? crawling + 1 : 0;
    if (crawling >= 3) {
      if (near) return near_answer();
      return no_solution("SQP crawls (three steps in a row cut to 1/16 or less)");
    }
    // A full step below 1e-6 onto a point that meets the constraints to 1e-10 converged: the
    // next iteration would only confirm it (its step, quadratically smaller, is what the test
    // above waits for), at the cost of another Hessian, basis and subproblem (the bench grid's
    // median limited negative EI design 7 % fewer instructions; 2700 random requests' lengths
    // unchanged; the caller's settle on the active set polishes the point further).
    if (taken == 1.0 && held_to == 1.0 && step_size <= 1e-6 && violation(at) <= 1e-10)
      return converged();
    // The point a full step reached, nearly converged, is the fallback too.
    if (taken == 1.0 && held_to == 1.0 && step_size <= kNearStep && violation(at) <= kNearViolation)
      keep_near();
    curved_mu.head(ke) = nu;
    for (Eigen::Index j = 0; j < kl; ++j) curved_mu(ke + j) = lambda(j);
    held_rows = qp_rows;
  }
  if (near) return near_answer();
  return no_solution("SQP did not converge in " + std::to_string(max_iterations) + " iterations");
}

}  // namespace quell::shaping
