#pragma once
/// A small dense strictly convex quadratic programme,
///   min 1/2 x^T G x + a^T x   subject to   Ce x = de,   Ci x <= di,
/// solved exactly by the dual active-set method of Goldfarb and Idnani (Math. Programming 27,
/// 1983): from the unconstrained minimum, the equalities and then the most violated
/// inequality join one at a time, each step keeping the multipliers of the active set
/// non-negative (an inequality whose multiplier would turn negative leaves). It needs no
/// feasible start and ends at the optimum or proves the constraints inconsistent. The
/// subproblem of the sequential quadratic programming designer (solve_min_length_sqp), sized
/// for tens of unknowns and constraints: every step re-factors the active set densely.

#include <vector>

#include <Eigen/Core>

#include "quell/core/expected.hpp"

namespace quell::shaping {

struct DenseQpSolution {
  Eigen::VectorXd x;
  /// Multipliers with G x + a + Ce^T nu + Ci^T lambda = 0: nu (one per equality, any sign)
  /// and lambda (one per inequality, >= 0, zero where the inequality is inactive).
  Eigen::VectorXd eq_multipliers, ineq_multipliers;
  std::vector<Eigen::Index> active;  ///< the inequalities held at the optimum (indices into Ci)
  int steps = 0;                     ///< primal and dual steps taken
};

/// Throws std::invalid_argument when the sizes disagree (G square m x m, a of m, Ce with m
/// columns and as many rows as de, likewise Ci and di), when an entry is not finite, or when G
/// is not positive definite. No solution when the constraints are inconsistent (equalities
/// that contradict each other, or no point meets every inequality with the equalities) or
/// the steps exceed 10 (m + rows) without settling (rounding on nearly dependent rows).
Expected<DenseQpSolution> solve_dense_qp(const Eigen::MatrixXd& g, const Eigen::VectorXd& a,
                                         const Eigen::MatrixXd& ce, const Eigen::VectorXd& de,
                                         const Eigen::MatrixXd& ci, const Eigen::VectorXd& di);

}  // namespace quell::shaping
