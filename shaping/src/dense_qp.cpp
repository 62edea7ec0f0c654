#include "quell/shaping/dense_qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "quell/core/validate.hpp"

namespace quell::shaping {

namespace {

template <class M>
void require_all_finite(const char* where, const char* name, const M& m) {
  if (!m.allFinite()) fail_input(where, std::string(name) + " has an entry that is not finite");
}

}  // namespace

Expected<DenseQpSolution> solve_dense_qp(const Eigen::MatrixXd& g, const Eigen::VectorXd& a,
                                         const Eigen::MatrixXd& ce, const Eigen::VectorXd& de,
                                         const Eigen::MatrixXd& ci, const Eigen::VectorXd& di) {
  constexpr const char* kWhere = "shaping::solve_dense_qp";
  const Eigen::Index m = g.rows();
  auto size = [](Eigen::Index r, Eigen::Index c) {
    return std::to_string(r) + " x " + std::to_string(c);
  };
  if (g.cols() != m || a.size() != m)
    fail_input(kWhere, "G is " + size(g.rows(), g.cols()) + " and a has " +
                           std::to_string(a.size()) + " entries; G must be square, a its size");
  if ((ce.rows() > 0 && ce.cols() != m) || ce.rows() != de.size())
    fail_input(kWhere, "Ce is " + size(ce.rows(), ce.cols()) + " and de has " +
                           std::to_string(de.size()) + " entries; Ce needs " + std::to_string(m) +
                           " columns and one row per entry of de");
  if ((ci.rows() > 0 && ci.cols() != m) || ci.rows() != di.size())
    fail_input(kWhere, "Ci is " + size(ci.rows(), ci.cols()) + " and di has " +
                           std::to_string(di.size()) + " entries; Ci needs " + std::to_string(m) +
                           " columns and one row per entry of di");
  require_all_finite(kWhere, "G", g);
  require_all_finite(kWhere, "a", a);
  require_all_finite(kWhere, "Ce", ce);
  require_all_finite(kWhere, "de", de);
  require_all_finite(kWhere, "Ci", ci);
  require_all_finite(kWhere, "di", di);
  // The work space, kept per thread (Eigen reallocates only when a size changes): the SQP
  // solves one programme of the same shape per iteration, and allocating these each time was
  // a tenth of a limited negative ZV design.
  thread_local struct {
    Eigen::LLT<Eigen::MatrixXd> llt;
    Eigen::MatrixXd g_inv, nn, g_nn, gram_store;
    Eigen::VectorXd b, scale, x, u_store, r_store, z, slack;
    std::vector<Eigen::Index> act;
  } work;
  Eigen::LLT<Eigen::MatrixXd>& llt = work.llt;
  llt.compute(g);
  if (llt.info() != Eigen::Success)
    fail_input(kWhere, "G is not positive definite (its Cholesky factorisation fails)");
  Eigen::MatrixXd& g_inv = work.g_inv;
  g_inv.setIdentity(m, m);
  llt.solveInPlace(g_inv);

  // Every constraint as n^T x >= b (an equality n^T x = b), the rows scaled to unit norm so
  // one tolerance serves all: the equalities first, then the inequalities (n = -Ci_i, b = -di_i).
  const Eigen::Index ke = ce.rows(), ki = ci.rows();
  Eigen::MatrixXd& nn = work.nn;
  Eigen::VectorXd &b = work.b, &scale = work.scale;
  nn.resize(m, ke + ki);
  b.resize(ke + ki);
  scale.resize(ke + ki);
  if (ke > 0) nn.leftCols(ke) = ce.transpose();
  if (ki > 0) nn.rightCols(ki) = -ci.transpose();
  b.head(ke) = de;
  b.tail(ki) = -di;
  for (Eigen::Index i = 0; i < ke + ki; ++i) {
    const double norm = nn.col(i).norm();
    scale(i) = norm > 0.0 ? norm : 1.0;
    nn.col(i) /= scale(i);
    b(i) /= scale(i);
  }
  // G^-1 n for every constraint, formed once: each step needs the active ones and the joining one.
  Eigen::MatrixXd& g_nn = work.g_nn;
  g_nn = g_inv.lazyProduct(nn);  // small: no blocked product

  DenseQpSolution out;
  Eigen::VectorXd& x = work.x;
  x.noalias() = -g_inv.lazyProduct(a);
  // The active constraints (columns of nn) and their multipliers u (G x + a = sum u_i n_i):
  // independent normals, so at most m of them but for rounding on nearly dependent ones.
  const Eigen::Index most = ke + ki;
  std::vector<Eigen::Index>& act = work.act;
  act.clear();
  act.reserve(static_cast<std::size_t>(most));
  Eigen::VectorXd &u_store = work.u_store, &r_store = work.r_store, &z = work.z,
                  &slack = work.slack;
  u_store.resize(most);
  r_store.resize(most);
  z.resize(m);
  slack.resize(most);
  Eigen::MatrixXd& gram_store = work.gram_store;
  gram_store.resize(most, most);
  Eigen::Index q = 0;  // act.size()
  auto u = [&] { return u_store.head(q); };
  auto r = [&] { return r_store.head(q); };
  // z = H n_p (the primal step) and r = N* n_p (the dual step) for the active set's N:
  // N* = (N^T G^-1 N)^-1 N^T G^-1 and H = G^-1 - G^-1 N N*.
  auto directions = [&](Eigen::Index p) {
    z = g_nn.col(p);
    if (q == 0) return;
    // The active normals' Gram matrix N^T G^-1 N (lower triangle) and N^T G^-1 n_p.
    auto gram = gram_store.topLeftCorner(q, q);
    auto fill = [&] {
      for (Eigen::Index i = 0; i < q; ++i) {
        const Eigen::Index c = act[static_cast<std::size_t>(i)];
        r_store(i) = nn.col(c).dot(g_nn.col(p));
        for (Eigen::Index j = 0; j <= i; ++j)
          gram(i, j) = nn.col(c).dot(g_nn.col(act[static_cast<std::size_t>(j)]));
      }
    };
    fill();
    auto rq = r_store.head(q);
    // Cholesky in place (no allocation per step): the Gram matrix of independent normals is
    // positive definite; LDLT takes over where rounding on nearly dependent ones spoils that.
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> chol(gram);
    if (chol.info() == Eigen::Success) {
      chol.solveInPlace(rq);
    } else {
      fill();
      const Eigen::VectorXd rhs = rq;
      rq = Eigen::MatrixXd(gram).selfadjointView<Eigen::Lower>().ldlt().solve(rhs);
    }
    for (Eigen::Index i = 0; i < q; ++i)
      z.noalias() -= r_store(i) * g_nn.col(act[static_cast<std::size_t>(i)]);
  };
  auto dependent = [&](Eigen::Index p) {
    // n_p in the span of the active normals: its curvature along z is rounding.
    return z.dot(nn.col(p)) <= 1e-12 * nn.col(p).dot(g_nn.col(p));
  };
  auto join = [&](Eigen::Index p, double up) {
    act.push_back(p);
    u_store(q++) = up;
  };
  const double tol = 1e-11;
  const int max_steps = 10 * static_cast<int>(m + ke + ki);

  for (Eigen::Index p = 0; p < ke; ++p) {
    directions(p);
    const double s = nn.col(p).dot(x) - b(p);
    if (dependent(p)) {
      if (std::abs(s) > tol * (1.0 + x.lpNorm<Eigen::Infinity>()))
        return no_solution("the equalities are inconsistent (equality " + std::to_string(p) +
                           " contradicts the ones before it)");
      continue;
    }
    const double t = -s / z.dot(nn.col(p));
    x += t * z;
    u() -= t * r();
    join(p, t);
    ++out.steps;
  }

  for (;;) {
    // The most violated inequality.
    Eigen::Index p = -1;
    double worst = -tol * (1.0 + x.lpNorm<Eigen::Infinity>());
    slack.noalias() = nn.transpose().lazyProduct(x);  // every row's n^T x at once
    for (Eigen::Index i = ke; i < ke + ki; ++i) {
      if (std::find(act.begin(), act.end(), i) != act.end()) continue;
      const double s = slack(i) - b(i);
      if (s < worst) {
        worst = s;
        p = i;
      }
    }
    if (p < 0) break;
    double up = 0.0;  // p's multiplier as it joins
    for (;;) {
      if (++out.steps > max_steps)
        return no_solution("the active set did not settle within " + std::to_string(max_steps) +
                           " steps");
      directions(p);
      // The dual step's limit: the first active inequality whose multiplier reaches zero.
      double t1 = std::numeric_limits<double>::infinity();
      std::size_t leave = act.size();
      for (std::size_t j = 0; j < act.size(); ++j)
        if (act[j] >= ke && r_store(static_cast<Eigen::Index>(j)) > 0.0) {
          const double t =
              u_store(static_cast<Eigen::Index>(j)) / r_store(static_cast<Eigen::Index>(j));
          if (t < t1) {
            t1 = t;
            leave = j;
          }
        }
      const bool dep = dependent(p);
      if (dep && leave == act.size())
        return no_solution("the constraints are inconsistent (inequality " +
                           std::to_string(p - ke) + " cannot be met with the others)");
      const double s = nn.col(p).dot(x) - b(p);
      const double t2 = dep ? std::numeric_limits<double>::infinity() : -s / z.dot(nn.col(p));
      const double t = std::min(t1, t2);
      if (!dep) x += t * z;
      u() -= t * r();
      up += t;
      if (t2 <= t1) {
        join(p, up);
        break;
      }
      // An inequality leaves (its multiplier is zero); p is tried again against the rest.
      act.erase(act.begin() + static_cast<std::ptrdiff_t>(leave));
      for (auto j = static_cast<Eigen::Index>(leave); j + 1 < q; ++j) u_store(j) = u_store(j + 1);
      --q;
    }
  }

  out.x = x;
  out.eq_multipliers = Eigen::VectorXd::Zero(ke);
  out.ineq_multipliers = Eigen::VectorXd::Zero(ki);
  for (std::size_t j = 0; j < act.size(); ++j) {
    const Eigen::Index c = act[j];
    const double v = u_store(static_cast<Eigen::Index>(j)) / scale(c);
    if (c < ke) {
      out.eq_multipliers(c) = -v;
    } else {
      out.ineq_multipliers(c - ke) = std::max(0.0, v);
      out.active.push_back(c - ke);
    }
  }
  return out;
}

}  // namespace quell::shaping
