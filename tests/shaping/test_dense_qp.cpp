// The dense QP (dense_qp.hpp): a hand-solved case, seeded random programmes against an
// independent solution (every active set enumerated, the one whose KKT point is feasible with
// non-negative multipliers kept), the KKT conditions of every answer, and its refusals.

#include <cmath>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "quell/shaping/dense_qp.hpp"

namespace qs = quell::shaping;

namespace {

// The optimum by enumeration: for each set S of inequalities held as equations, the KKT
// system of min 1/2 x^T G x + a^T x with Ce x = de and Ci_S x = di_S; the one that meets every
// inequality with multipliers >= 0 is the optimum (unique: G is positive definite).
std::optional<Eigen::VectorXd> by_enumeration(const Eigen::MatrixXd& g, const Eigen::VectorXd& a,
                                              const Eigen::MatrixXd& ce, const Eigen::VectorXd& de,
                                              const Eigen::MatrixXd& ci,
                                              const Eigen::VectorXd& di) {
  const Eigen::Index m = g.rows(), ke = ce.rows(), ki = ci.rows();
  for (unsigned mask = 0; mask < (1U << ki); ++mask) {
    std::vector<Eigen::Index> s;
    for (Eigen::Index i = 0; i < ki; ++i)
      if ((mask >> i) & 1U) s.push_back(i);
    const auto k = ke + static_cast<Eigen::Index>(s.size());
    if (k > m) continue;
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(m + k, m + k);
    Eigen::VectorXd rhs(m + k);
    kkt.topLeftCorner(m, m) = g;
    rhs.head(m) = -a;
    for (Eigen::Index j = 0; j < k; ++j) {
      const Eigen::VectorXd row =
          j < ke ? Eigen::VectorXd(ce.row(j).transpose())
                 : Eigen::VectorXd(ci.row(s[static_cast<std::size_t>(j - ke)]).transpose());
      kkt.block(0, m + j, m, 1) = row;
      kkt.block(m + j, 0, 1, m) = row.transpose();
      rhs(m + j) = j < ke ? de(j) : di(s[static_cast<std::size_t>(j - ke)]);
    }
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(kkt);
    if (!lu.isInvertible()) continue;
    const Eigen::VectorXd sol = lu.solve(rhs);
    const Eigen::VectorXd x = sol.head(m);
    bool ok = true;
    for (Eigen::Index j = ke; j < k; ++j) ok = ok && sol(m + j) >= -1e-9;
    for (Eigen::Index i = 0; i < ki; ++i) ok = ok && ci.row(i).dot(x) <= di(i) + 1e-9;
    if (ok) return x;
  }
  return std::nullopt;
}

// Stationarity, feasibility, dual feasibility and complementarity of an answer.
void expect_kkt(const qs::DenseQpSolution& s, const Eigen::MatrixXd& g, const Eigen::VectorXd& a,
                const Eigen::MatrixXd& ce, const Eigen::VectorXd& de, const Eigen::MatrixXd& ci,
                const Eigen::VectorXd& di, const std::string& where) {
  const double scale = 1.0 + s.x.lpNorm<Eigen::Infinity>();
  const Eigen::VectorXd stat =
      g * s.x + a + ce.transpose() * s.eq_multipliers + ci.transpose() * s.ineq_multipliers;
  EXPECT_LT(stat.lpNorm<Eigen::Infinity>(), 1e-9 * scale) << where << " stationarity";
  if (ce.rows() > 0) {
    EXPECT_LT((ce * s.x - de).lpNorm<Eigen::Infinity>(), 1e-9 * scale) << where << " equalities";
  }
  for (Eigen::Index i = 0; i < ci.rows(); ++i) {
    const double slack = ci.row(i).dot(s.x) - di(i);
    EXPECT_LT(slack, 1e-9 * scale) << where << " inequality " << i;
    EXPECT_GE(s.ineq_multipliers(i), 0.0) << where << " multiplier " << i;
    EXPECT_LT(std::abs(s.ineq_multipliers(i) * slack), 1e-8 * scale)
        << where << " complementarity " << i;
  }
}

}  // namespace

TEST(DenseQp, ProjectsOntoAHalfPlane) {
  // min (x - 1)^2 + (y - 2)^2 with x + y <= 1: the projection (0, 1), multiplier 2.
  const Eigen::MatrixXd g = 2.0 * Eigen::MatrixXd::Identity(2, 2);
  const Eigen::VectorXd a = Eigen::Vector2d(-2.0, -4.0);
  const Eigen::MatrixXd ci = Eigen::RowVector2d(1.0, 1.0);
  const Eigen::VectorXd di = Eigen::VectorXd::Constant(1, 1.0);
  const auto s = qs::solve_dense_qp(g, a, Eigen::MatrixXd(0, 2), Eigen::VectorXd(0), ci, di);
  ASSERT_TRUE(s.has_value()) << s.error().reason;
  EXPECT_NEAR(s->x(0), 0.0, 1e-14);
  EXPECT_NEAR(s->x(1), 1.0, 1e-14);
  EXPECT_NEAR(s->ineq_multipliers(0), 2.0, 1e-13);
  ASSERT_EQ(s->active.size(), 1U);
  // With the equality x = 0.25 as well: (0.25, 0.75), the inequality still binding.
  const Eigen::MatrixXd ce = Eigen::RowVector2d(1.0, 0.0);
  const Eigen::VectorXd de = Eigen::VectorXd::Constant(1, 0.25);
  const auto t = qs::solve_dense_qp(g, a, ce, de, ci, di);
  ASSERT_TRUE(t.has_value()) << t.error().reason;
  EXPECT_NEAR(t->x(0), 0.25, 1e-14);
  EXPECT_NEAR(t->x(1), 0.75, 1e-14);
  expect_kkt(*t, g, a, ce, de, ci, di, "with the equality");
}

TEST(DenseQp, MatchesEnumerationOnSeededProgrammes) {
  const unsigned seed = 20261222;
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_int_distribution<int> dims(1, 5), eqs(0, 2), ineqs(0, 7);
  std::uniform_real_distribution<double> slack(0.0, 1.0);
  int binding = 0;
  for (int k = 0; k < 400; ++k) {
    const Eigen::Index m = dims(rng);
    const Eigen::Index ke = std::min<Eigen::Index>(eqs(rng), m - 1), ki = ineqs(rng);
    auto random = [&](Eigen::Index r, Eigen::Index c) {
      Eigen::MatrixXd x(r, c);
      for (Eigen::Index i = 0; i < r; ++i)
        for (Eigen::Index j = 0; j < c; ++j) x(i, j) = normal(rng);
      return x;
    };
    const Eigen::MatrixXd l = random(m, m);
    const Eigen::MatrixXd g = l * l.transpose() + 0.1 * Eigen::MatrixXd::Identity(m, m);
    const Eigen::VectorXd a = random(m, 1);
    // Feasible by construction: every constraint met at x0, the inequalities with slack.
    const Eigen::VectorXd x0 = random(m, 1);
    const Eigen::MatrixXd ce = random(ke, m), ci = random(ki, m);
    const Eigen::VectorXd de = ce * x0;
    Eigen::VectorXd di = ci * x0;
    for (Eigen::Index i = 0; i < ki; ++i) di(i) += slack(rng);
    const std::string where = "seed " + std::to_string(seed) + " case " + std::to_string(k);
    const auto s = qs::solve_dense_qp(g, a, ce, de, ci, di);
    ASSERT_TRUE(s.has_value()) << where << ": " << s.error().reason;
    expect_kkt(*s, g, a, ce, de, ci, di, where);
    const auto e = by_enumeration(g, a, ce, de, ci, di);
    ASSERT_TRUE(e.has_value()) << where;
    EXPECT_LT((s->x - *e).lpNorm<Eigen::Infinity>(), 1e-8 * (1.0 + e->lpNorm<Eigen::Infinity>()))
        << where;
    if (!s->active.empty()) ++binding;
  }
  // Most programmes have an inequality binding at the optimum (the test exercises the dual
  // steps, not only the unconstrained minimum).
  EXPECT_GT(binding, 200);
}

TEST(DenseQp, ProvesInconsistency) {
  const Eigen::MatrixXd g = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::VectorXd a = Eigen::VectorXd::Zero(2);
  // x <= -1 and -x <= -1 (x >= 1).
  Eigen::MatrixXd ci(2, 2);
  ci << 1.0, 0.0, -1.0, 0.0;
  const Eigen::VectorXd di = Eigen::Vector2d(-1.0, -1.0);
  const auto s = qs::solve_dense_qp(g, a, Eigen::MatrixXd(0, 2), Eigen::VectorXd(0), ci, di);
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().reason.find("inconsistent"), std::string::npos) << s.error().reason;
  // Two equalities x + y = 1 and 2 x + 2 y = 3.
  Eigen::MatrixXd ce(2, 2);
  ce << 1.0, 1.0, 2.0, 2.0;
  const auto t = qs::solve_dense_qp(g, a, ce, Eigen::Vector2d(1.0, 3.0), Eigen::MatrixXd(0, 2),
                                    Eigen::VectorXd(0));
  ASSERT_FALSE(t.has_value());
  EXPECT_NE(t.error().reason.find("equalities are inconsistent"), std::string::npos)
      << t.error().reason;
  // The same equalities consistent (2 x + 2 y = 2): the dependent one is dropped.
  const auto u = qs::solve_dense_qp(g, a, ce, Eigen::Vector2d(1.0, 2.0), Eigen::MatrixXd(0, 2),
                                    Eigen::VectorXd(0));
  ASSERT_TRUE(u.has_value()) << u.error().reason;
  EXPECT_NEAR(u->x(0), 0.5, 1e-14);
  EXPECT_NEAR(u->x(1), 0.5, 1e-14);
}

TEST(DenseQp, RejectsMalformedProgrammes) {
  const Eigen::MatrixXd g = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::VectorXd a = Eigen::VectorXd::Zero(2);
  const Eigen::MatrixXd none(0, 2);
  const Eigen::VectorXd empty(0);
  EXPECT_THROW((void)qs::solve_dense_qp(g, Eigen::VectorXd::Zero(3), none, empty, none, empty),
               std::invalid_argument);
  EXPECT_THROW((void)qs::solve_dense_qp(g, a, Eigen::MatrixXd::Ones(1, 3), Eigen::VectorXd::Ones(1),
                                        none, empty),
               std::invalid_argument);
  EXPECT_THROW((void)qs::solve_dense_qp(g, a, none, empty, Eigen::MatrixXd::Ones(2, 2),
                                        Eigen::VectorXd::Ones(1)),
               std::invalid_argument);
  EXPECT_THROW((void)qs::solve_dense_qp(-g, a, none, empty, none, empty), std::invalid_argument);
  Eigen::VectorXd bad = a;
  bad(1) = std::nan("");
  EXPECT_THROW((void)qs::solve_dense_qp(g, bad, none, empty, none, empty), std::invalid_argument);
}
