#include "quell/shaping/dense_qp.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "quell/core/validate.hpp"

namespace quell::shaping {

namespace {

template <class M>
void require_all_finite(const char* where, const char* name, const M& m) {
  if (!m.allFinite()) fail_input(where, std::string(name) + " has an entry that is not finite");
}

// The method for G of m x m, m = M when M > 0 (the loops' trip counts then known to the
// compiler: unrolled for the SQP's reduced programmes of 2 to 6 unknowns, a third of the
// instructions), else g.rows(). Inputs validated by solve_dense_qp.
template <int M>
Expected<DenseQpSolution> dense_qp_core(const Eigen::MatrixXd& g, const Eigen::VectorXd& a,
                                        const Eigen::MatrixXd& ce, const Eigen::VectorXd& de,
                                        const Eigen::MatrixXd& ci, const Eigen::VectorXd& di) {
  constexpr const char* kWhere = "shaping::solve_dense_qp";
  const Eigen::Index m = M > 0 ? M : g.rows();
  // G = L L^T. Every constraint as n^T x >= b (an equality n^T x = b), the rows scaled to unit
  // norm so one tolerance serves all: the equalities first, then the inequalities (n = -Ci_i,
  // b = -di_i). Per constraint, w = L^-1 n and G^-1 n = L^-T w, formed once: the active set's
  // Gram matrix N^T G^-1 N is W^T W, and each step needs G^-1 n of the active ones and the
  // joining one. Plain loops over contiguous rows (one per constraint), the work space kept per
  // thread: at these sizes (the SQP's reduced programmes have 2 to 6 unknowns and about 20
  // rows) Eigen's dynamic-size products and triangular solves cost several times as much.
  thread_local Eigen::LLT<Eigen::MatrixXd> llt;
  llt.compute(g);
  if (llt.info() != Eigen::Success)
    fail_input(kWhere, "G is not positive definite (its Cholesky factorisation fails)");
  const Eigen::MatrixXd& l = llt.matrixLLT();  // lower triangle: L
  const Eigen::Index ke = ce.rows(), ki = ci.rows(), most = ke + ki;
  const auto mm = static_cast<std::size_t>(m), kk = static_cast<std::size_t>(most);
  thread_local std::vector<double> nn, wn, gn, b, scale, x, z, u, r, gram, t, li, inv_g;
  thread_local std::vector<Eigen::Index> act;
  thread_local std::vector<char> held, ready;
  nn.resize(kk * mm);
  wn.resize(kk * mm);
  gn.resize(kk * mm);
  b.resize(kk);
  scale.resize(kk);
  x.resize(mm);
  z.resize(mm);
  u.resize(kk);
  r.resize(kk);
  gram.resize(kk * kk);
  inv_g.resize(kk);
  t.resize(mm);
  held.assign(kk, 0);
  ready.assign(kk, 0);
  auto dot = [m](const double* p, const double* q) {
    double s = 0.0;
    for (Eigen::Index i = 0; i < m; ++i) s += p[i] * q[i];
    return s;
  };
  // L^-1 (lower triangular, row-major), by forward substitution on the unit columns, once:
  // then each constraint's L^-1 n and L^-T w are products whose rows are independent (the
  // substitutions' chains of dependent steps, once per constraint, were most of the QP's time).
  li.assign(mm * mm, 0.0);
  for (Eigen::Index c = 0; c < m; ++c)
    for (Eigen::Index i = c; i < m; ++i) {
      double s = i == c ? 1.0 : 0.0;
      for (Eigen::Index j = c; j < i; ++j) s -= l(i, j) * li[static_cast<std::size_t>(j * m + c)];
      li[static_cast<std::size_t>(i * m + c)] = s / l(i, i);
    }
  auto lower_solve = [&](const double* v, double* out) {  // out = L^-1 v
    for (Eigen::Index i = 0; i < m; ++i) {
      double s = 0.0;
      for (Eigen::Index j = 0; j <= i; ++j) s += li[static_cast<std::size_t>(i * m + j)] * v[j];
      out[i] = s;
    }
  };
  auto upper_solve = [&](const double* v, double* out) {  // out = L^-T v
    for (Eigen::Index i = 0; i < m; ++i) {
      double s = 0.0;
      for (Eigen::Index j = i; j < m; ++j) s += li[static_cast<std::size_t>(j * m + i)] * v[j];
      out[i] = s;
    }
  };
  for (Eigen::Index c = 0; c < most; ++c) {
    double* n = &nn[static_cast<std::size_t>(c) * mm];
    double bc = 0.0;
    if (c < ke) {
      for (Eigen::Index i = 0; i < m; ++i) n[i] = ce(c, i);
      bc = de(c);
    } else {
      for (Eigen::Index i = 0; i < m; ++i) n[i] = -ci(c - ke, i);
      bc = -di(c - ke);
    }
    const double norm = std::sqrt(dot(n, n));
    const double sc = norm > 0.0 ? norm : 1.0;
    const double inv_sc = 1.0 / sc;
    for (Eigen::Index i = 0; i < m; ++i) n[i] *= inv_sc;
    scale[static_cast<std::size_t>(c)] = sc;
    b[static_cast<std::size_t>(c)] = bc * inv_sc;
  }
  // A constraint's w and G^-1 n, formed when it is first taken up (the slacks need only n and
  // b, and most of the SQP's rows are never violated on the way: their solves were a third of
  // the QP's time).
  auto prepare = [&](Eigen::Index c) {
    if (ready[static_cast<std::size_t>(c)]) return;
    double* w = &wn[static_cast<std::size_t>(c) * mm];
    lower_solve(&nn[static_cast<std::size_t>(c) * mm], w);
    upper_solve(w, &gn[static_cast<std::size_t>(c) * mm]);
    ready[static_cast<std::size_t>(c)] = 1;
  };
  auto n_of = [&](Eigen::Index c) { return &nn[static_cast<std::size_t>(c) * mm]; };
  auto w_of = [&](Eigen::Index c) { return &wn[static_cast<std::size_t>(c) * mm]; };
  auto gn_of = [&](Eigen::Index c) { return &gn[static_cast<std::size_t>(c) * mm]; };

  DenseQpSolution out;
  // The unconstrained minimum x = -G^-1 a.
  for (Eigen::Index i = 0; i < m; ++i) z[static_cast<std::size_t>(i)] = -a(i);
  lower_solve(z.data(), t.data());
  upper_solve(t.data(), x.data());
  // The active constraints and their multipliers u (G x + a = sum u_i n_i): independent
  // normals, so at most m of them but for rounding on nearly dependent ones.
  act.clear();
  act.reserve(kk);
  Eigen::Index q = 0;  // act.size()
  // z = H n_p (the primal step) and r = N* n_p (the dual step) for the active set's N:
  // N* = (N^T G^-1 N)^-1 N^T G^-1 and H = G^-1 - G^-1 N N*.
  auto directions = [&](Eigen::Index p) {
    prepare(p);
    const double* gp = gn_of(p);
    for (std::size_t i = 0; i < mm; ++i) z[i] = gp[i];
    if (q == 0) return;
    const auto qq = static_cast<std::size_t>(q);
    // The Gram matrix W_A^T W_A (lower triangle, row-major q x q) and W_A^T w_p.
    const double* wp = w_of(p);
    auto fill = [&] {
      for (std::size_t i = 0; i < qq; ++i) {
        const double* wi = w_of(act[i]);
        r[i] = dot(wi, wp);
        for (std::size_t j = 0; j <= i; ++j) gram[i * qq + j] = dot(wi, w_of(act[j]));
      }
    };
    fill();
    // Cholesky in place: the Gram matrix of independent normals is positive definite; LDLT
    // takes over where rounding on nearly dependent ones spoils that.
    bool pd = true;
    for (std::size_t j = 0; j < qq && pd; ++j) {
      double d = gram[j * qq + j];
      for (std::size_t k = 0; k < j; ++k) d -= gram[j * qq + k] * gram[j * qq + k];
      if (!(d > 0.0)) {
        pd = false;
        break;
      }
      const double ljj = std::sqrt(d), inv = 1.0 / ljj;
      gram[j * qq + j] = ljj;
      inv_g[j] = inv;
      for (std::size_t i = j + 1; i < qq; ++i) {
        double s = gram[i * qq + j];
        for (std::size_t k = 0; k < j; ++k) s -= gram[i * qq + k] * gram[j * qq + k];
        gram[i * qq + j] = s * inv;
      }
    }
    if (pd) {
      for (std::size_t i = 0; i < qq; ++i) {  // L y = r
        double s = r[i];
        for (std::size_t k = 0; k < i; ++k) s -= gram[i * qq + k] * r[k];
        r[i] = s * inv_g[i];
      }
      for (std::size_t i = qq; i-- > 0;) {  // L^T r = y
        double s = r[i];
        for (std::size_t k = i + 1; k < qq; ++k) s -= gram[k * qq + i] * r[k];
        r[i] = s * inv_g[i];
      }
    } else {
      fill();  // the factorisation overwrote it
      using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
      const Eigen::Map<const RowMajor> full(gram.data(), q, q);
      Eigen::Map<Eigen::VectorXd> rq(r.data(), q);
      rq = full.selfadjointView<Eigen::Lower>().ldlt().solve(Eigen::VectorXd(rq));
    }
    for (std::size_t i = 0; i < qq; ++i) {
      const double* gi = gn_of(act[i]);
      for (std::size_t j = 0; j < mm; ++j) z[j] -= r[i] * gi[j];
    }
  };
  auto dependent = [&](Eigen::Index p) {
    // n_p in the span of the active normals: its curvature along z is rounding.
    return dot(z.data(), n_of(p)) <= 1e-12 * dot(w_of(p), w_of(p));
  };
  auto join = [&](Eigen::Index p, double up) {
    act.push_back(p);
    held[static_cast<std::size_t>(p)] = 1;
    u[static_cast<std::size_t>(q++)] = up;
  };
  auto x_inf = [&] {
    double v = 0.0;
    for (std::size_t i = 0; i < mm; ++i) v = std::max(v, std::abs(x[i]));
    return v;
  };
  auto step = [&](double s, bool primal) {  // x += s z (when primal), u -= s r (active part)
    if (primal)
      for (std::size_t i = 0; i < mm; ++i) x[i] += s * z[i];
    for (std::size_t i = 0; i < static_cast<std::size_t>(q); ++i) u[i] -= s * r[i];
  };
  const double tol = 1e-11;
  const int max_steps = 10 * static_cast<int>(m + ke + ki);

  for (Eigen::Index p = 0; p < ke; ++p) {
    directions(p);
    const double s = dot(n_of(p), x.data()) - b[static_cast<std::size_t>(p)];
    if (dependent(p)) {
      if (std::abs(s) > tol * (1.0 + x_inf()))
        return no_solution("the equalities are inconsistent (equality " + std::to_string(p) +
                           " contradicts the ones before it)");
      continue;
    }
    const double tp = -s / dot(z.data(), n_of(p));
    step(tp, true);
    join(p, tp);
    ++out.steps;
  }

  for (;;) {
    // The most violated inequality.
    Eigen::Index p = -1;
    double worst = -tol * (1.0 + x_inf());
    for (Eigen::Index i = ke; i < most; ++i) {
      if (held[static_cast<std::size_t>(i)]) continue;
      const double s = dot(n_of(i), x.data()) - b[static_cast<std::size_t>(i)];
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
        if (act[j] >= ke && r[j] > 0.0) {
          const double tj = u[j] / r[j];
          if (tj < t1) {
            t1 = tj;
            leave = j;
          }
        }
      const bool dep = dependent(p);
      if (dep && leave == act.size())
        return no_solution("the constraints are inconsistent (inequality " +
                           std::to_string(p - ke) + " cannot be met with the others)");
      const double s = dot(n_of(p), x.data()) - b[static_cast<std::size_t>(p)];
      const double t2 = dep ? std::numeric_limits<double>::infinity() : -s / dot(z.data(), n_of(p));
      const double tt = std::min(t1, t2);
      step(tt, !dep);
      up += tt;
      if (t2 <= t1) {
        join(p, up);
        break;
      }
      // An inequality leaves (its multiplier is zero); p is tried again against the rest.
      held[static_cast<std::size_t>(act[leave])] = 0;
      act.erase(act.begin() + static_cast<std::ptrdiff_t>(leave));
      for (std::size_t j = leave; j + 1 < static_cast<std::size_t>(q); ++j) u[j] = u[j + 1];
      --q;
    }
  }

  out.x = Eigen::Map<const Eigen::VectorXd>(x.data(), m);
  out.eq_multipliers = Eigen::VectorXd::Zero(ke);
  out.ineq_multipliers = Eigen::VectorXd::Zero(ki);
  for (std::size_t j = 0; j < act.size(); ++j) {
    const Eigen::Index c = act[j];
    const double v = u[j] / scale[static_cast<std::size_t>(c)];
    if (c < ke) {
      out.eq_multipliers(c) = -v;
    } else {
      out.ineq_multipliers(c - ke) = std::max(0.0, v);
      out.active.push_back(c - ke);
    }
  }
  return out;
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
  using Core = Expected<DenseQpSolution> (*)(const Eigen::MatrixXd&, const Eigen::VectorXd&,
                                             const Eigen::MatrixXd&, const Eigen::VectorXd&,
                                             const Eigen::MatrixXd&, const Eigen::VectorXd&);
  // The method unrolled for 1 to 6 unknowns (index m), for any size at index 0.
  constexpr std::array<Core, 7> kCores{dense_qp_core<0>, dense_qp_core<1>, dense_qp_core<2>,
                                       dense_qp_core<3>, dense_qp_core<4>, dense_qp_core<5>,
                                       dense_qp_core<6>};
  return kCores[static_cast<std::size_t>(m < 7 ? m : 0)](g, a, ce, de, ci, di);
}

}  // namespace quell::shaping
