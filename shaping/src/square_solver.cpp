#include "quell/shaping/square_solver.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"

namespace quell::shaping {

namespace {

// The packed unknowns, as a vector or a view of the caller's array (no copy).
using Unknowns = Eigen::Ref<const Eigen::VectorXd>;

// Work vectors of jacobian() and weighted_hessian(), kept per thread: they run at every row
// evaluation of every solver, and allocating them each time was a tenth of an active-set
// solve. Neither calls itself or the other.
struct Scratch {
  std::vector<std::complex<double>> dv, dvp, d0, d1;
};
Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

struct Layout {
  const SquareProblem* p = nullptr;
  std::size_t n = 0;
  bool free_amps = true;
  [[nodiscard]] std::size_t amp_unknowns() const { return free_amps ? n : 0; }
  [[nodiscard]] std::size_t time_offset() const { return amp_unknowns(); }
  [[nodiscard]] std::size_t zero_offset() const { return amp_unknowns() + n - 1; }
  [[nodiscard]] std::size_t hump_offset() const { return zero_offset() + p->free_zeros; }
  [[nodiscard]] std::size_t unknowns() const { return hump_offset() + p->free_humps; }
  [[nodiscard]] std::size_t equations() const {
    std::size_t e = free_amps ? 1 : 0;
    e += p->at_model == ModelCondition::kZero
             ? 2 * (1 + static_cast<std::size_t>(p->model_derivatives))
         : p->at_model == ModelCondition::kHump ? 2
                                                : 0;
    for (const ExtraModeZero& m : p->extra_modes)
      e += 2 * (1 + static_cast<std::size_t>(m.derivatives));
    return e + 2 * p->free_zeros + 2 * p->free_humps + rigid_equations();
  }
  [[nodiscard]] std::size_t rigid_equations() const {
    return p->rigid_body == RigidBody::kRestToRest         ? 2
           : p->rigid_body == RigidBody::kConstantVelocity ? 1
                                                           : 0;
  }
  double amp(const Unknowns& z, std::size_t i) const {
    return free_amps ? z(static_cast<Eigen::Index>(i)) : p->fixed_amplitudes[i];
  }
  double tau(const Unknowns& z, std::size_t i) const {
    return i == 0 ? 0.0 : z(static_cast<Eigen::Index>(time_offset() + i - 1));
  }
};

// Each impulse's lambda_i = -zeta_m (tau_n - tau_i) + i q tau_i (q = sqrt(1 - zeta_m^2)) and
// E_i = exp(lambda_i r) at a ratio r for a mode's damping zeta_m: the one formula of the
// Jacobians' and the Hessians' exponentials (residuals() keeps its own, as the cheaper
// evaluation and the cross-check). The last few sets are kept per thread and returned again for
// the same times, ratio and damping (the same values, so a caller cannot tell): a Hessian
// follows the rows at the same point, and its exponentials were a third of a limited negative
// EI design's sine-cosine pairs. Valid until the next call.
struct ImpulseTerms {
  double r = 0.0, zeta = 0.0;
  std::vector<double> taus;
  std::vector<std::complex<double>> lam, ex;
};
const ImpulseTerms& impulse_terms(const Unknowns& z, const Layout& L, double r, double mode_zeta) {
  constexpr std::size_t kKept = 8;
  thread_local std::array<ImpulseTerms, kKept> ring;
  thread_local std::size_t used = 0, next = 0;
  const std::size_t n = L.n;
  for (std::size_t e = 0; e < used; ++e) {
    const ImpulseTerms& t = ring[e];
    if (t.r != r || t.zeta != mode_zeta || t.taus.size() != n) continue;
    bool same = true;
    for (std::size_t i = 1; i < n && same; ++i) same = t.taus[i] == L.tau(z, i);
    if (same) return t;
  }
  ImpulseTerms& t = ring[next];
  next = (next + 1) % kKept;
  used = std::min(used + 1, kKept);
  t.r = r;
  t.zeta = mode_zeta;
  t.taus.resize(n);
  t.lam.resize(n);
  t.ex.resize(n);
  const double q = std::sqrt(1.0 - mode_zeta * mode_zeta);
  const double tau_n = L.tau(z, n - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const double tau = L.tau(z, i);
    t.taus[i] = tau;
    t.lam[i] = std::complex<double>(-mode_zeta * (tau_n - tau), q * tau);
    t.ex[i] = std::polar(std::exp(-mode_zeta * r * (tau_n - tau)), r * q * tau);
  }
  return t;
}

struct Sums {
  double c = 0, s = 0, dc = 0, ds = 0;
};

// C + iS at ratio r, and its derivative by r.
Sums sums(const Unknowns& z, const Layout& L, double r, double zeta) {
  const double q = std::sqrt(1.0 - zeta * zeta);
  const double tau_n = L.tau(z, L.n - 1);
  Sums out;
  for (std::size_t i = 0; i < L.n; ++i) {
    const double a = L.amp(z, i), tau = L.tau(z, i);
    const double e = std::exp(-zeta * r * (tau_n - tau));
    const double cs = std::cos(r * q * tau), sn = std::sin(r * q * tau);
    out.c += a * e * cs;
    out.s += a * e * sn;
    out.dc += a * e * (-zeta * (tau_n - tau) * cs - q * tau * sn);
    out.ds += a * e * (-zeta * (tau_n - tau) * sn + q * tau * cs);
  }
  return out;
}

// sum A_i tau_i^k exp(-zeta r (tau_n - tau_i)) exp(i r q tau_i): the k-th frequency
// derivative of the vibration vector at ratio r, up to a non-zero factor.
std::pair<double, double> moment(const Unknowns& z, const Layout& L, int k, double zeta, double r) {
  const double q = std::sqrt(1.0 - zeta * zeta);
  const double tau_n = L.tau(z, L.n - 1);
  double c = 0, s = 0;
  for (std::size_t i = 0; i < L.n; ++i) {
    const double a = L.amp(z, i), tau = L.tau(z, i);
    const double w =
        a * std::pow(tau / std::max(tau_n, 1e-300), k) * std::exp(-zeta * r * (tau_n - tau));
    c += w * std::cos(r * q * tau);
    s += w * std::sin(r * q * tau);
  }
  return {c, s};
}

Eigen::VectorXd residuals(const Unknowns& z, const Layout& L, double zeta) {
  const SquareProblem& p = *L.p;
  Eigen::VectorXd f(static_cast<Eigen::Index>(L.equations()));
  Eigen::Index k = 0;
  if (L.free_amps) {
    double sum = 0;
    for (std::size_t i = 0; i < L.n; ++i) sum += L.amp(z, i);
    f(k++) = sum - 1.0;
  }
  auto hump_at = [&](double r) {
    const Sums s = sums(z, L, r, zeta);
    f(k++) = s.c * s.c + s.s * s.s - p.vtol * p.vtol;
    f(k++) = s.c * s.dc + s.s * s.ds;
  };
  auto zero_at = [&](double r) {
    const Sums s = sums(z, L, r, zeta);
    f(k++) = s.c;
    f(k++) = s.s;
  };
  auto zero_with_derivatives = [&](double r, double mode_zeta, int derivatives) {
    for (int d = 0; d <= derivatives; ++d) {
      const auto [c, s] = moment(z, L, d, mode_zeta, r);
      f(k++) = c;
      f(k++) = s;
    }
  };
  if (p.at_model == ModelCondition::kZero) {
    zero_with_derivatives(1.0, zeta, p.model_derivatives);
  } else if (p.at_model == ModelCondition::kHump) {
    hump_at(1.0);
  }
  for (const ExtraModeZero& m : p.extra_modes)
    zero_with_derivatives(m.ratio, m.zeta, m.derivatives);
  for (std::size_t j = 0; j < p.free_zeros; ++j)
    zero_at(z(static_cast<Eigen::Index>(L.zero_offset() + j)));
  for (std::size_t j = 0; j < p.free_humps; ++j)
    hump_at(z(static_cast<Eigen::Index>(L.hump_offset() + j)));
  if (p.rigid_body != RigidBody::kNone) {
    double first = 0, second = 0;  // sum A_i tau_i, sum A_i tau_i^2
    for (std::size_t i = 0; i < L.n; ++i) {
      const double a = L.amp(z, i), tau = L.tau(z, i);
      first += a * tau;
      second += a * tau * tau;
    }
    if (p.rigid_body == RigidBody::kRestToRest) {
      f(k++) = first / std::sqrt(2.0 * p.rigid_distance);
      f(k++) = second / (2.0 * p.rigid_distance) - 1.0;
    } else {
      f(k++) = -first / p.rigid_velocity - 1.0;
    }
  }
  return f;
}

// The rigid-body rows' factors: s1 sum A_i tau_i (rest to rest: / sqrt(2 d); constant
// velocity: -1 / v) and s2 sum A_i tau_i^2 (1 / (2 d)), as residuals() writes them.
std::pair<double, double> rigid_scales(const SquareProblem& p) {
  const bool rest = p.rigid_body == RigidBody::kRestToRest;
  return {rest ? 1.0 / std::sqrt(2.0 * p.rigid_distance) : -1.0 / p.rigid_velocity,
          1.0 / (2.0 * p.rigid_distance)};
}

// The analytic Jacobian of residuals(). Writing each impulse's term of C + iS at ratio r as
// A_i exp(lambda_i r), lambda_i = -zeta (tau_n - tau_i) + i q tau_i, the derivatives are
//   by A_i:     exp(lambda_i r)
//   by tau_i:   A_i r (zeta + i q) exp(lambda_i r)   (own term; tau_1 = 0 is not an unknown)
//   by tau_n:   additionally -zeta r (C + iS)         (tau_n sits in every exponent)
//   by r:       sum A_i lambda_i exp(lambda_i r)      (= dC + i dS)
// and those of dC + i dS = sum A_i lambda_i exp(lambda_i r) follow from the same rules, with
// the second derivative by r, sum A_i lambda_i^2 exp(lambda_i r), for the hump slopes.
// With `values` not null, also residuals() at z from the same exponentials (one pass instead
// of two; residuals() alone stays the line searches' cheaper evaluation and the cross-check).
// Into `jac` (equations x unknowns, zero on entry; column- or row-major) and values[0..e).
template <class Out>
void fill_jacobian(const Unknowns& z, const Layout& L, double zeta, Out& jac, double* values) {
  using Cx = std::complex<double>;
  const SquareProblem& p = *L.p;
  const auto m = static_cast<Eigen::Index>(L.unknowns());
  auto put_value = [&](Eigen::Index row, double v) {
    if (values != nullptr) values[row] = v;
  };
  const std::size_t n = L.n;
  const double tau_n = L.tau(z, n - 1);
  const auto amp_col = [&](std::size_t i) { return static_cast<Eigen::Index>(i); };
  const auto tau_col = [&](std::size_t i) {
    return static_cast<Eigen::Index>(L.time_offset() + i - 1);
  };
  const Eigen::Index last_col = tau_col(n - 1);
  Scratch& work = scratch();
  work.dv.resize(static_cast<std::size_t>(m));
  work.dvp.resize(static_cast<std::size_t>(m));
  const Cx* lam = nullptr;
  const Cx* ex = nullptr;
  Eigen::Map<Eigen::VectorXcd> dv(work.dv.data(), m), dvp(work.dvp.data(), m);
  Eigen::Index k = 0;

  auto terms = [&](double r, double mode_zeta) {
    const ImpulseTerms& t = impulse_terms(z, L, r, mode_zeta);
    lam = t.lam.data();
    ex = t.ex.data();
    return Cx(mode_zeta, std::sqrt(1.0 - mode_zeta * mode_zeta));  // d lambda_i / d tau_i
  };
  auto put_pair = [&](const Eigen::Map<Eigen::VectorXcd>& d, Cx value) {
    put_value(k, value.real());
    put_value(k + 1, value.imag());
    jac.row(k++) = d.real().transpose();
    jac.row(k++) = d.imag().transpose();
  };
  // Fills dv (of C + iS) and dvp (of dC + i dS) at ratio r; `ratio_col` < 0 when r is fixed.
  auto feature = [&](double r, Eigen::Index ratio_col, Cx& v, Cx& vp) {
    const Cx dl = terms(r, zeta);
    v = vp = 0.0;
    Cx vpp = 0.0;
    dv.setZero();
    dvp.setZero();
    for (std::size_t i = 0; i < n; ++i) {
      const double a = L.amp(z, i);
      const Cx t = a * ex[i];
      v += t;
      vp += lam[i] * t;
      vpp += lam[i] * lam[i] * t;
      if (L.free_amps) {
        dv(amp_col(i)) = ex[i];
        dvp(amp_col(i)) = lam[i] * ex[i];
      }
      if (i > 0) {
        dv(tau_col(i)) = r * dl * t;
        dvp(tau_col(i)) = dl * (1.0 + lam[i] * r) * t;
      }
    }
    dv(last_col) += -zeta * r * v;
    dvp(last_col) += -zeta * (v + r * vp);
    if (ratio_col >= 0) {
      dv(ratio_col) = vp;
      dvp(ratio_col) = vpp;
    }
  };
  auto hump_at = [&](double r, Eigen::Index ratio_col) {
    Cx v, vp;
    feature(r, ratio_col, v, vp);
    put_value(k, std::norm(v) - p.vtol * p.vtol);
    put_value(k + 1, v.real() * vp.real() + v.imag() * vp.imag());
    for (Eigen::Index j = 0; j < m; ++j) {
      jac(k, j) = 2.0 * (v.real() * dv(j).real() + v.imag() * dv(j).imag());
      jac(k + 1, j) = dv(j).real() * vp.real() + dv(j).imag() * vp.imag() +
                      v.real() * dvp(j).real() + v.imag() * dvp(j).imag();
    }
    k += 2;
  };
  auto zero_at = [&](double r, Eigen::Index ratio_col) {
    Cx v, vp;
    feature(r, ratio_col, v, vp);
    put_pair(dv, v);
  };
  // Moments sum A_i rho_i^d exp(lambda_i r), rho_i = tau_i / tau_n, at a fixed ratio.
  auto zero_with_derivatives = [&](double r, double mode_zeta, int derivatives) {
    const Cx dl = terms(r, mode_zeta);
    const double tn = std::max(tau_n, 1e-300);
    for (int d = 0; d <= derivatives; ++d) {
      dv.setZero();
      Cx mom = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const double a = L.amp(z, i), rho = L.tau(z, i) / tn;
        // rho^d and d rho^(d - 1) / tn: the zero and first moments (the vibration limits and
        // samples, every evaluation of the band solvers) without pow, which was 5 % of an FS
        // design; the same values (pow is exact for exponents 0 and 1).
        const double w = d == 0 ? 1.0 : d == 1 ? rho : std::pow(rho, d);
        mom += a * w * ex[i];
        if (L.free_amps) dv(amp_col(i)) = w * ex[i];
        if (i > 0) {
          const double dw = d == 0 ? 0.0 : d == 1 ? 1.0 / tn : d * std::pow(rho, d - 1) / tn;
          dv(tau_col(i)) = a * (dw + w * r * dl) * ex[i];
        }
      }
      dv(last_col) += -(d / tn + mode_zeta * r) * mom;
      put_pair(dv, mom);
    }
  };

  if (L.free_amps) {
    double sum = 0;
    for (std::size_t i = 0; i < n; ++i) sum += L.amp(z, i);
    put_value(k, sum - 1.0);
    jac.row(k).head(static_cast<Eigen::Index>(n)).setOnes();
    ++k;
  }
  if (p.at_model == ModelCondition::kZero) {
    zero_with_derivatives(1.0, zeta, p.model_derivatives);
  } else if (p.at_model == ModelCondition::kHump) {
    hump_at(1.0, -1);
  }
  for (const ExtraModeZero& mode : p.extra_modes)
    zero_with_derivatives(mode.ratio, mode.zeta, mode.derivatives);
  for (std::size_t j = 0; j < p.free_zeros; ++j) {
    const auto c = static_cast<Eigen::Index>(L.zero_offset() + j);
    zero_at(z(c), c);
  }
  for (std::size_t j = 0; j < p.free_humps; ++j) {
    const auto c = static_cast<Eigen::Index>(L.hump_offset() + j);
    hump_at(z(c), c);
  }
  // Rigid-body rows: d(sum A_i tau_i^k) = tau_i^k dA_i + k A_i tau_i^(k-1) dtau_i.
  if (p.rigid_body != RigidBody::kNone) {
    const bool rest = p.rigid_body == RigidBody::kRestToRest;
    const auto [s1, s2] = rigid_scales(p);
    double first = 0, second = 0;  // sum A_i tau_i, sum A_i tau_i^2
    for (std::size_t i = 0; i < n; ++i) {
      const double a = L.amp(z, i), tau = L.tau(z, i);
      first += a * tau;
      second += a * tau * tau;
      if (L.free_amps) {
        jac(k, amp_col(i)) = s1 * tau;
        if (rest) jac(k + 1, amp_col(i)) = s2 * tau * tau;
      }
      if (i > 0) {
        jac(k, tau_col(i)) = s1 * a;
        if (rest) jac(k + 1, tau_col(i)) = s2 * 2.0 * a * tau;
      }
    }
    if (rest) {
      put_value(k, s1 * first);
      put_value(k + 1, s2 * second - 1.0);
    } else {
      put_value(k, s1 * first - 1.0);
    }
    k += rest ? 2 : 1;
  }
}

Eigen::MatrixXd jacobian(const Unknowns& z, const Layout& L, double zeta,
                         Eigen::VectorXd* values = nullptr) {
  const auto e = static_cast<Eigen::Index>(L.equations());
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(e, static_cast<Eigen::Index>(L.unknowns()));
  if (values != nullptr) values->resize(e);
  fill_jacobian(z, L, zeta, jac, values != nullptr ? values->data() : nullptr);
  return jac;
}

// The Hessian of sum_k w_k f_k (f = residuals()) with the Jacobian's rules carried one order
// further. Each impulse's term of F_d = sum A_i lambda_i^d exp(lambda_i r) (d = 0: C + iS,
// d = 1: its derivative by r) depends on the unknowns through A_i, lambda_i and r only, and
// lambda_i = (zeta + iq) tau_i - zeta tau_n is linear in the times, so the Hessian is the sum
// over impulses of the local second derivatives in (A_i, lambda_i, r), with E = exp(lambda r),
//   d = 0:  AA 0, A lambda r E, A r lambda E, lambda lambda A r^2 E, lambda r A (1 + r lambda) E,
//           r r A lambda^2 E;
//   d = 1:  AA 0, A lambda (1 + r lambda) E, A r lambda^2 E, lambda lambda A (2 r + r^2 lambda) E,
//           lambda r A (2 lambda + r lambda^2) E, r r A lambda^3 E,
// mapped to the unknowns by the (complex) coefficients of A_i, lambda_i and r in them. A zero
// row pair (C, S) with weights (w_c, w_s) adds Re(conj(w) H F_0), w = w_c + i w_s; a hump pair
// (|F_0|^2 - V^2, Re(conj F_0 F_1)) with weights (w_1, w_2) adds the outer products
// 2 w_1 Re(conj dF_0 dF_0^T) + w_2 Re(conj dF_0 dF_1^T + conj dF_1 dF_0^T) and
// Re((2 w_1 conj F_0 + w_2 conj F_1) H F_0 + w_2 conj F_0 H F_1).
void weighted_hessian(const Unknowns& z, const Layout& L, double zeta, const double* w,
                      Eigen::Ref<Eigen::MatrixXd> h) {
  using Cx = std::complex<double>;
  const SquareProblem& p = *L.p;
  const auto m = static_cast<Eigen::Index>(L.unknowns());
  h.setZero();
  const std::size_t n = L.n;
  const double tau_n = L.tau(z, n - 1);
  const auto tau_col = [&](std::size_t i) {
    return static_cast<Eigen::Index>(L.time_offset() + i - 1);
  };
  const Eigen::Index last_col = tau_col(n - 1);
  Scratch& work = scratch();
  work.d0.resize(static_cast<std::size_t>(m));
  work.d1.resize(static_cast<std::size_t>(m));
  Eigen::Map<Eigen::VectorXcd> d0(work.d0.data(), m), d1(work.d1.data(), m);
  Eigen::Index k = 0;
  // Adds x at (a, b) and (b, a), or once on the diagonal.
  auto sym = [&](Eigen::Index a, Eigen::Index b, double x) {
    h(a, b) += x;
    if (a != b) h(b, a) += x;
  };
  // Adds Re(c0 H F_0 + c1 H F_1) at ratio r (`ratio_col` < 0: fixed) for damping mode_zeta
  // when `second` (the first pass of a hump needs F_0 and F_1 only); fills d0, d1 with dF_0,
  // dF_1 and returns F_0, F_1. Impulse i's local variables map to the unknowns as
  // A_i -> its amplitude column (free amplitudes), r -> ratio_col, and lambda_i by
  // coefficients on at most two time columns: beta on tau_i (i > 0) and -zeta on tau_n (i <
  // n - 1; tau_n's own term is beta - zeta). Without `second`, F_0 and F_1 alone, each
  // impulse's lambda_i and exp(lambda_i r) (impulse_terms, kept for the pass with `second`
  // that follows at the same ratio, the hump's).
  auto feature = [&](double r, Eigen::Index ratio_col, double mode_zeta, Cx c0, Cx c1, Cx& f0,
                     Cx& f1, bool second) {
    const double q = std::sqrt(1.0 - mode_zeta * mode_zeta);
    const Cx beta(mode_zeta, q);
    const ImpulseTerms& terms = impulse_terms(z, L, r, mode_zeta);
    d0.setZero();
    d1.setZero();
    f0 = f1 = 0.0;
    double h_rr = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double a = L.amp(z, i);
      const Cx lam = terms.lam[i];
      const Cx e = terms.ex[i];
      if (!second) {
        f0 += a * e;
        f1 += a * lam * e;
        continue;
      }
      Eigen::Index col[2] = {-1, -1};
      Cx kc[2];
      int nc = 0;
      if (i > 0) {
        col[nc] = tau_col(i);
        kc[nc++] = i + 1 == n ? beta - mode_zeta : beta;
      }
      if (i + 1 < n) {
        col[nc] = last_col;
        kc[nc++] = -mode_zeta;
      }
      const Eigen::Index ac = L.free_amps ? static_cast<Eigen::Index>(i) : -1;
      f0 += a * e;
      f1 += a * lam * e;
      // First derivatives by (A, lambda, r) of the two terms, scattered into dF_0, dF_1.
      const Cx g0l = a * r * e, g1l = a * (1.0 + r * lam) * e;
      if (ac >= 0) {
        d0(ac) += e;
        d1(ac) += lam * e;
      }
      for (int u = 0; u < nc; ++u) {
        d0(col[u]) += g0l * kc[u];
        d1(col[u]) += g1l * kc[u];
      }
      if (ratio_col >= 0) {
        d0(ratio_col) += a * lam * e;
        d1(ratio_col) += a * lam * lam * e;
      }
      const Cx ce = c0 * e, c1e = c1 * e;
      const Cx al = r * ce + (1.0 + r * lam) * c1e;
      const Cx ll = a * (r * r * ce + (2.0 * r + r * r * lam) * c1e);
      for (int u = 0; u < nc; ++u) {
        if (ac >= 0) sym(ac, col[u], (al * kc[u]).real());
        for (int v = u; v < nc; ++v) sym(col[u], col[v], (ll * kc[u] * kc[v]).real());
      }
      if (ratio_col < 0) continue;
      const Cx ar = lam * ce + lam * lam * c1e;
      const Cx lr = a * ((1.0 + r * lam) * ce + (2.0 * lam + r * lam * lam) * c1e);
      if (ac >= 0) sym(ac, ratio_col, ar.real());
      for (int u = 0; u < nc; ++u) sym(col[u], ratio_col, (lr * kc[u]).real());
      h_rr += (a * (lam * lam * ce + lam * lam * lam * c1e)).real();
    }
    if (ratio_col >= 0) h(ratio_col, ratio_col) += h_rr;
  };
  auto zero_at = [&](double r, Eigen::Index ratio_col, double mode_zeta) {
    Cx f0, f1;
    feature(r, ratio_col, mode_zeta, Cx(w[k], -w[k + 1]), 0.0, f0, f1, true);
    k += 2;
  };
  // The frequency-derivative rows at a fixed ratio r: the moments M_d = sum A_i g_i with
  // g_i = rho_i^d E_i, rho_i = tau_i / tau_n, E_i = exp(lambda_i r) (fill_jacobian's
  // zero_with_derivatives), d = 1..derivatives after the zero row pair (d = 0, zero_at). Each
  // impulse's term depends on A_i, tau_i and tau_n: second derivatives A g_xy and cross terms
  // g_x, with g_xy = w_xy E + w_x E_y + w_y E_x + w E_xy (w = rho^d; E_x = r (dlambda/dx) E).
  // The first impulse (rho = 0) has no term for d >= 1, the last (rho = 1) only tau_n's.
  auto moments_at = [&](double r, double mode_zeta, int derivatives) {
    zero_at(r, -1, mode_zeta);
    const double q = std::sqrt(1.0 - mode_zeta * mode_zeta);
    const Cx beta(mode_zeta, q);
    const double tn = std::max(tau_n, 1e-300);
    const ImpulseTerms& terms = impulse_terms(z, L, r, mode_zeta);
    for (int d = 1; d <= derivatives; ++d) {
      const Cx c(w[k], -w[k + 1]);
      const double dd = d;
      for (std::size_t i = 1; i < n; ++i) {
        const double a = L.amp(z, i), tau = L.tau(z, i);
        const Eigen::Index ac = L.free_amps ? static_cast<Eigen::Index>(i) : -1;
        const Cx e = terms.ex[i];
        if (i + 1 == n) {  // rho = 1: g = E, E' = r i q E by tau_n
          const Cx e1 = r * Cx(0.0, q) * e;
          if (ac >= 0) sym(ac, last_col, (c * e1).real());
          h(last_col, last_col) += (c * a * r * Cx(0.0, q) * e1).real();
          continue;
        }
        const double rho = tau / tn;
        const double w0 = std::pow(rho, d), wi = dd * std::pow(rho, d - 1) / tn, wn = -dd * w0 / tn,
                     wii = d >= 2 ? dd * (dd - 1) * std::pow(rho, d - 2) / (tn * tn) : 0.0,
                     win = -dd * dd * std::pow(rho, d - 1) / (tn * tn),
                     wnn = dd * (dd + 1) * w0 / (tn * tn);
        const Cx ei = r * beta, en = -r * mode_zeta;  // E_x / E by tau_i and tau_n
        const Cx gi = (wi + w0 * ei) * e, gn = (wn + w0 * en) * e;
        const Cx gii = (wii + 2.0 * wi * ei + w0 * ei * ei) * e;
        const Cx gin = (win + wi * en + wn * ei + w0 * ei * en) * e;
        const Cx gnn = (wnn + 2.0 * wn * en + w0 * en * en) * e;
        const Eigen::Index ti = tau_col(i);
        if (ac >= 0) {
          sym(ac, ti, (c * gi).real());
          sym(ac, last_col, (c * gn).real());
        }
        h(ti, ti) += (c * a * gii).real();
        sym(ti, last_col, (c * a * gin).real());
        h(last_col, last_col) += (c * a * gnn).real();
      }
      k += 2;
    }
  };
  auto hump_at = [&](double r, Eigen::Index ratio_col) {
    // The outer products need F_0, F_1 first: one pass for them (no Hessian), then the pass.
    const double w1 = w[k], w2 = w[k + 1];
    Cx f0, f1;
    feature(r, ratio_col, zeta, 0.0, 0.0, f0, f1, false);
    feature(r, ratio_col, zeta, 2.0 * w1 * std::conj(f0) + w2 * std::conj(f1), w2 * std::conj(f0),
            f0, f1, true);
    // Re(conj dF_0 dF_0^T) = a a^T + b b^T for dF_0 = a + ib, and likewise the cross terms.
    for (Eigen::Index b = 0; b < m; ++b) {
      const Cx u0 = d0(b), u1 = d1(b);
      for (Eigen::Index a = 0; a < m; ++a) {
        const Cx v0 = d0(a), v1 = d1(a);
        h(a, b) += 2.0 * w1 * (v0.real() * u0.real() + v0.imag() * u0.imag()) +
                   w2 * (v0.real() * u1.real() + v0.imag() * u1.imag() + v1.real() * u0.real() +
                         v1.imag() * u0.imag());
      }
    }
    k += 2;
  };
  if (L.free_amps) ++k;  // unity gain: linear
  if (p.at_model == ModelCondition::kZero) {
    moments_at(1.0, zeta, p.model_derivatives);
  } else if (p.at_model == ModelCondition::kHump) {
    hump_at(1.0, -1);
  }
  for (const ExtraModeZero& mode : p.extra_modes)
    moments_at(mode.ratio, mode.zeta, mode.derivatives);
  for (std::size_t j = 0; j < p.free_zeros; ++j) {
    const auto c = static_cast<Eigen::Index>(L.zero_offset() + j);
    zero_at(z(c), c, zeta);
  }
  for (std::size_t j = 0; j < p.free_humps; ++j) {
    const auto c = static_cast<Eigen::Index>(L.hump_offset() + j);
    hump_at(z(c), c);
  }
  if (p.rigid_body != RigidBody::kNone) {
    // s1 sum A_i tau_i and s2 sum A_i tau_i^2: d2 / dA_i dtau_i = s1, 2 s2 tau_i;
    // d2 / dtau_i^2 = 2 s2 A_i.
    const bool rest = p.rigid_body == RigidBody::kRestToRest;
    const auto [s1, s2] = rigid_scales(p);
    const double w1 = w[k], w2 = rest ? w[k + 1] : 0.0;
    for (std::size_t i = 1; i < n; ++i) {
      const Eigen::Index t = tau_col(i);
      if (L.free_amps) {
        const auto a = static_cast<Eigen::Index>(i);
        const double x = w1 * s1 + w2 * 2.0 * s2 * L.tau(z, i);
        h(a, t) += x;
        h(t, a) += x;
      }
      h(t, t) += w2 * 2.0 * s2 * L.amp(z, i);
    }
  }
}

Layout layout_of(const SquareProblem& p) {
  Layout L;
  L.p = &p;
  L.n = p.impulses;
  L.free_amps = p.fixed_amplitudes.empty();
  return L;
}

Eigen::VectorXd pack(const Layout& L, const SquareState& s, double w_m) {
  Eigen::VectorXd z(static_cast<Eigen::Index>(L.unknowns()));
  if (L.free_amps)
    for (std::size_t i = 0; i < L.n; ++i) z(static_cast<Eigen::Index>(i)) = s.impulses[i].amplitude;
  for (std::size_t i = 1; i < L.n; ++i)
    z(static_cast<Eigen::Index>(L.time_offset() + i - 1)) = w_m * s.impulses[i].time_s;
  for (std::size_t j = 0; j < L.p->free_zeros; ++j)
    z(static_cast<Eigen::Index>(L.zero_offset() + j)) = s.zero_ratios[j];
  for (std::size_t j = 0; j < L.p->free_humps; ++j)
    z(static_cast<Eigen::Index>(L.hump_offset() + j)) = s.hump_ratios[j];
  return z;
}

SquareState unpack(const Layout& L, const Unknowns& z, double w_m) {
  SquareState s;
  for (std::size_t i = 0; i < L.n; ++i) s.impulses.push_back({L.tau(z, i) / w_m, L.amp(z, i)});
  for (std::size_t j = 0; j < L.p->free_zeros; ++j)
    s.zero_ratios.push_back(z(static_cast<Eigen::Index>(L.zero_offset() + j)));
  for (std::size_t j = 0; j < L.p->free_humps; ++j)
    s.hump_ratios.push_back(z(static_cast<Eigen::Index>(L.hump_offset() + j)));
  return s;
}

double newton(Eigen::VectorXd& z, const Layout& L, double zeta, int& iterations) {
  Eigen::VectorXd f, ft;
  Eigen::MatrixXd jac = jacobian(z, L, zeta, &f), jt;
  bool jac_at_z = true;    // jac is the Jacobian at z
  bool full_steps = true;  // the last step was a full one
  for (int it = 0; it < 30 && f.lpNorm<Eigen::Infinity>() > 1e-14; ++it) {
    if (!jac_at_z) jac = jacobian(z, L, zeta);
    const Eigen::VectorXd step = jac.partialPivLu().solve(-f);
    if (!step.allFinite()) break;
    double lambda = 1.0;
    const double norm0 = f.norm();
    bool improved = false;
    for (int ls = 0; ls < 30; ++ls, lambda *= 0.5) {
      Eigen::VectorXd trial = z + lambda * step;
      // The full step evaluates the Jacobian with the residuals (one pass) while full steps
      // are being taken; shorter ones, and the full step after a shortened one, the residuals
      // alone (a refused trial's Jacobian would be wasted).
      if (ls == 0 && full_steps) {
        jt = jacobian(trial, L, zeta, &ft);
      } else {
        ft = residuals(trial, L, zeta);
      }
      if (ft.allFinite() && ft.norm() < norm0) {
        z = trial;
        f = ft;
        jac_at_z = ls == 0 && full_steps;
        full_steps = ls == 0;
        if (jac_at_z) jac.swap(jt);
        improved = true;
        break;
      }
    }
    ++iterations;
    if (!improved) break;
  }
  return f.lpNorm<Eigen::Infinity>();
}

constexpr double kConverged = 1e-12;

}  // namespace

void check_square(const SquareProblem& p) {
  constexpr const char* kWhere = "shaping::solve_square";
  if (p.impulses < 2)
    fail_input(kWhere, "impulses = " + std::to_string(p.impulses) + " must be >= 2");
  if (!p.fixed_amplitudes.empty() && p.fixed_amplitudes.size() != p.impulses)
    fail_input(kWhere, "fixed_amplitudes has " + std::to_string(p.fixed_amplitudes.size()) +
                           " values for " + std::to_string(p.impulses) + " impulses");
  if (p.model_derivatives < 0 || p.model_derivatives > 4)
    fail_input(kWhere,
               "model_derivatives = " + std::to_string(p.model_derivatives) + " must be in [0, 4]");
  if (p.rigid_body == RigidBody::kRestToRest)
    require_positive(kWhere, "rigid_distance", p.rigid_distance);
  if (p.rigid_body == RigidBody::kConstantVelocity)
    require_positive(kWhere, "rigid_velocity", p.rigid_velocity);
  const Layout L = layout_of(p);
  if (L.unknowns() != L.equations())
    fail_input(kWhere, "the problem has " + std::to_string(L.equations()) + " equations for " +
                           std::to_string(L.unknowns()) + " unknowns; it must be square");
}

Expected<SquareSolution> solve_square(const SquareProblem& problem, double frequency_hz,
                                      double zeta, const SquareState& start) {
  check_square(problem);
  const Layout L = layout_of(problem);
  if (start.impulses.size() != L.n || start.zero_ratios.size() != problem.free_zeros ||
      start.hump_ratios.size() != problem.free_humps)
    fail_input("shaping::solve_square", "start does not match the problem's unknowns");
  const double w_m = rad_per_s(frequency_hz);
  Eigen::VectorXd z = pack(L, start, w_m);
  SquareSolution sol;
  sol.max_equation_error = newton(z, L, zeta, sol.newton_iterations);
  if (!(sol.max_equation_error < kConverged))
    return no_solution("Newton did not converge (max equation error " +
                       format_number(sol.max_equation_error) + ")");
  sol.state = unpack(L, z, w_m);
  return sol;
}

Expected<SquareSolution> continue_along(const Homotopy& path, double frequency_hz,
                                        const SquareState& start, double first_step,
                                        double max_step) {
  constexpr const char* kWhere = "shaping::continue_along";
  require_in_range(kWhere, "first_step", first_step, 0.0, false, 1.0, true);
  require_in_range(kWhere, "max_step", max_step, 0.0, false, 1.0, true);
  const double w_m = rad_per_s(frequency_hz);
  SquareProblem p = path.problem(0.0);
  check_square(p);
  const std::size_t unknowns = layout_of(p).unknowns();
  Eigen::VectorXd z = pack(layout_of(p), start, w_m);
  SquareSolution sol;
  double err = newton(z, layout_of(p), path.zeta(0.0), sol.newton_iterations);
  if (!(err < kConverged))
    return no_solution(
        "Newton did not converge at the start of the continuation (max equation error " +
        format_number(err) + ")");
  double done = 0.0, step = first_step, lam_prev = 0.0;
  Eigen::VectorXd z_prev = z;
  while (done < 1.0) {
    const double next = std::min(1.0, done + step);
    SquareProblem pn = path.problem(next);
    check_square(pn);
    if (layout_of(pn).unknowns() != unknowns)
      fail_input(kWhere, "the homotopy changes the number of unknowns along the way");
    Eigen::VectorXd trial = z;
    if (done > lam_prev) trial += (z - z_prev) * ((next - done) / (done - lam_prev));
    const double e = newton(trial, layout_of(pn), path.zeta(next), sol.newton_iterations);
    if (e < kConverged) {
      z_prev = z;
      lam_prev = done;
      z = trial;
      done = next;
      err = e;
      p = std::move(pn);
      step = std::min(max_step, 2.0 * step);
    } else if ((step *= 0.5) < 1e-4) {
      return no_solution("continuation stopped " + format_number(done) +
                         " of the way (max equation error " + format_number(e) + ")");
    }
  }
  sol.max_equation_error = err;
  sol.state = unpack(layout_of(p), z, w_m);
  return sol;
}

std::size_t unknown_count(const SquareProblem& problem) {
  return layout_of(problem).unknowns();
}

std::size_t equation_count(const SquareProblem& problem) {
  return layout_of(problem).equations();
}

std::vector<double> pack_state(const SquareProblem& problem, const SquareState& state,
                               double frequency_hz) {
  const Layout L = layout_of(problem);
  if (state.impulses.size() != L.n || state.zero_ratios.size() != problem.free_zeros ||
      state.hump_ratios.size() != problem.free_humps)
    fail_input("shaping::pack_state", "state does not match the problem's unknowns");
  const Eigen::VectorXd z = pack(L, state, rad_per_s(frequency_hz));
  return {z.data(), z.data() + z.size()};
}

SquareState unpack_state(const SquareProblem& problem, const std::vector<double>& unknowns,
                         double frequency_hz) {
  const Layout L = layout_of(problem);
  if (unknowns.size() != L.unknowns())
    fail_input("shaping::unpack_state", "unknowns has " + std::to_string(unknowns.size()) +
                                            " values; the problem has " +
                                            std::to_string(L.unknowns()));
  return unpack(L, Eigen::Map<const Eigen::VectorXd>(unknowns.data(), L.unknowns()),
                rad_per_s(frequency_hz));
}

void evaluate_equations(const SquareProblem& problem, double zeta, const double* unknowns,
                        double* values, double* jacobian_row_major) {
  const Layout L = layout_of(problem);
  const auto m = static_cast<Eigen::Index>(L.unknowns());
  const auto e = static_cast<Eigen::Index>(L.equations());
  const Eigen::Map<const Eigen::VectorXd> z(unknowns, m);
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  if (jacobian_row_major == nullptr) {
    if (values != nullptr) Eigen::Map<Eigen::VectorXd>(values, e) = residuals(z, L, zeta);
    return;
  }
  Eigen::Map<RowMajor> jac(jacobian_row_major, e, m);
  jac.setZero();
  fill_jacobian(z, L, zeta, jac, values);
}

void evaluate_weighted_hessian(const SquareProblem& problem, double zeta, const double* unknowns,
                               const double* weights, double* hessian) {
  const Layout L = layout_of(problem);
  const auto m = static_cast<Eigen::Index>(L.unknowns());
  const Eigen::Map<const Eigen::VectorXd> z(unknowns, m);
  // Symmetric: row- and column-major agree.
  weighted_hessian(z, L, zeta, weights, Eigen::Map<Eigen::MatrixXd>(hessian, m, m));
}

Expected<SquareSolution> continue_in_zeta(const SquareProblem& problem, double frequency_hz,
                                          double zeta_from, double zeta_to,
                                          const SquareState& start, double step_scale) {
  require_damping("shaping::continue_in_zeta", "zeta_from", zeta_from);
  require_damping("shaping::continue_in_zeta", "zeta_to", zeta_to);
  require_in_range("shaping::continue_in_zeta", "step_scale", step_scale, 0.0, false, 1.0, true);
  const double span = std::abs(zeta_to - zeta_from);
  const Homotopy path{[&problem](double) { return problem; },
                      [=](double lam) { return zeta_from + lam * (zeta_to - zeta_from); }};
  auto r = continue_along(path, frequency_hz, start,
                          span > 0 ? std::min(1.0, 0.05 * step_scale / span) : 1.0,
                          span > 0 ? std::min(1.0, 0.1 * step_scale / span) : 1.0);
  if (!r)
    return no_solution("continuation in zeta from " + format_number(zeta_from) + " to " +
                       format_number(zeta_to) + ": " + r.error().reason);
  return r;
}

}  // namespace quell::shaping
