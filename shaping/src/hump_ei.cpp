#include "quell/shaping/hump_ei.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Dense>

#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/closed_form.hpp"

namespace quell::shaping {

namespace {

// Everything is non-dimensional: time tau = w_m t (rad), frequency ratio r = w / w_m.
// Unknowns z = [A_1..A_n, tau_2..tau_n, zero ratios (m_z), hump ratios (m_h)].
struct Layout {
  int n = 0;      // impulses
  int zeros = 0;  // zero frequencies other than the modelling one
  int humps = 0;  // hump frequencies other than the modelling one
  bool zero_at_model = false;
  [[nodiscard]] int unknowns() const { return 2 * n - 1 + zeros + humps; }
};

struct Sums {
  double c = 0, s = 0, dc = 0, ds = 0;  // C, S and their derivatives by r
};

// C + iS = sum A_i exp(-zeta r (tau_n - tau_i)) exp(i r sqrt(1-zeta^2) tau_i).
Sums sums(const Eigen::VectorXd& z, const Layout& L, double r, double zeta) {
  const double q = std::sqrt(1.0 - zeta * zeta);
  const double tau_n = z(2 * L.n - 2);
  Sums out;
  for (int i = 0; i < L.n; ++i) {
    const double a = z(i);
    const double tau = i == 0 ? 0.0 : z(L.n + i - 1);
    const double e = std::exp(-zeta * r * (tau_n - tau));
    const double cs = std::cos(r * q * tau);
    const double sn = std::sin(r * q * tau);
    out.c += a * e * cs;
    out.s += a * e * sn;
    out.dc += a * e * (-zeta * (tau_n - tau) * cs - q * tau * sn);
    out.ds += a * e * (-zeta * (tau_n - tau) * sn + q * tau * cs);
  }
  return out;
}

Eigen::VectorXd residuals(const Eigen::VectorXd& z, const Layout& L, double zeta, double vtol) {
  Eigen::VectorXd f(L.unknowns());
  int k = 0;
  double sum = 0;
  for (int i = 0; i < L.n; ++i) sum += z(i);
  f(k++) = sum - 1.0;
  auto zero_at = [&](double r) {
    const Sums s = sums(z, L, r, zeta);
    f(k++) = s.c;
    f(k++) = s.s;
  };
  auto hump_at = [&](double r) {
    const Sums s = sums(z, L, r, zeta);
    f(k++) = s.c * s.c + s.s * s.s - vtol * vtol;
    f(k++) = s.c * s.dc + s.s * s.ds;
  };
  if (L.zero_at_model) zero_at(1.0); else hump_at(1.0);
  for (int j = 0; j < L.zeros; ++j) zero_at(z(2 * L.n - 1 + j));
  for (int j = 0; j < L.humps; ++j) hump_at(z(2 * L.n - 1 + L.zeros + j));
  return f;
}

// Damped Newton with a central-difference Jacobian; returns the final max-norm residual.
double newton(Eigen::VectorXd& z, const Layout& L, double zeta, double vtol, int& iterations) {
  const int m = L.unknowns();
  Eigen::VectorXd f = residuals(z, L, zeta, vtol);
  for (int it = 0; it < 60 && f.lpNorm<Eigen::Infinity>() > 1e-14; ++it) {
    Eigen::MatrixXd jac(m, m);
    for (int j = 0; j < m; ++j) {
      const double h = 1e-7 * std::max(1.0, std::abs(z(j)));
      Eigen::VectorXd zp = z, zm = z;
      zp(j) += h;
      zm(j) -= h;
      jac.col(j) = (residuals(zp, L, zeta, vtol) - residuals(zm, L, zeta, vtol)) / (2 * h);
    }
    const Eigen::VectorXd step = jac.colPivHouseholderQr().solve(-f);
    double lambda = 1.0;
    const double norm0 = f.norm();
    bool improved = false;
    for (int ls = 0; ls < 30; ++ls, lambda *= 0.5) {
      Eigen::VectorXd trial = z + lambda * step;
      Eigen::VectorXd ft = residuals(trial, L, zeta, vtol);
      if (ft.allFinite() && ft.norm() < norm0) {
        z = trial;
        f = ft;
        improved = true;
        break;
      }
    }
    ++iterations;
    if (!improved) break;
  }
  return f.lpNorm<Eigen::Infinity>();
}

// Local extrema of the undamped sensitivity curve on each side of the modelling frequency,
// nearest first: the zeros and humps the continuation starts from.
void features(const ImpulseSequence& seq, int per_side, std::vector<double>& lower,
              std::vector<double>& upper) {
  constexpr double kStep = 1e-4;
  auto v = [&](double r) { return residual_vibration(seq, r, 0.0); };  // frequency 1 Hz
  auto scan = [&](double dir, std::vector<double>& out) {
    double r0 = 1.0, v0 = v(r0), r1 = 1.0 + dir * kStep, v1 = v(r1);
    while (static_cast<int>(out.size()) < per_side && r1 > kStep && r1 < 3.0) {
      const double r2 = r1 + dir * kStep, v2 = v(r2);
      if ((v1 < v0 && v1 <= v2) || (v1 > v0 && v1 >= v2)) {
        // Parabolic refinement of the extremum between r0 and r2.
        const double denom = v0 - 2 * v1 + v2;
        const double shift = denom != 0.0 ? 0.5 * (v0 - v2) / denom : 0.0;
        out.push_back(r1 + dir * kStep * shift);
      }
      r0 = r1; v0 = v1; r1 = r2; v1 = v2;
    }
  };
  scan(-1.0, lower);
  scan(+1.0, upper);
}

}  // namespace

Expected<HumpEiSolution> solve_hump_ei(int humps, double frequency_hz, double zeta, double vtol) {
  constexpr const char* kWhere = "shaping::solve_hump_ei";
  if (humps < 1 || humps > 3)
    fail_input(kWhere, "humps = " + std::to_string(humps) + " must be 1, 2 or 3");
  require_positive(kWhere, "frequency_hz", frequency_hz, "Hz");
  require_damping(kWhere, "zeta", zeta);
  require_in_range(kWhere, "vtol", vtol, 0.0, false, 1.0, false);

  const ImpulseSequence start = humps == 1 ? ei_undamped(1.0, vtol)
                                : humps == 2 ? ei2_undamped(1.0, vtol)
                                             : ei3_undamped(1.0, vtol);
  Layout L;
  L.n = humps + 2;
  L.zero_at_model = humps % 2 == 0;
  // Off-model features per side: Q of them, alternating, hump first for even Q.
  std::vector<double> lower, upper;
  features(start, humps, lower, upper);
  if (static_cast<int>(lower.size()) != humps || static_cast<int>(upper.size()) != humps)
    return no_solution("could not locate the undamped zeros and humps to start from");
  std::vector<double> zero_r, hump_r;
  for (int side = 0; side < 2; ++side) {
    const auto& list = side == 0 ? lower : upper;
    for (int j = 0; j < humps; ++j) {
      const bool is_zero = (humps % 2 == 1) ? (j % 2 == 0) : (j % 2 == 1);
      (is_zero ? zero_r : hump_r).push_back(list[j]);
    }
  }
  L.zeros = static_cast<int>(zero_r.size());
  L.humps = static_cast<int>(hump_r.size());

  Eigen::VectorXd z(L.unknowns());
  for (int i = 0; i < L.n; ++i) z(i) = start[i].amplitude;
  for (int i = 1; i < L.n; ++i) z(L.n + i - 1) = kTwoPi * start[i].time_s;  // w_m = 2 pi rad/s
  for (int j = 0; j < L.zeros; ++j) z(2 * L.n - 1 + j) = zero_r[j];
  for (int j = 0; j < L.humps; ++j) z(2 * L.n - 1 + L.zeros + j) = hump_r[j];

  HumpEiSolution sol;
  // Continuation in zeta from the undamped solution, with the step halved on failure.
  double err = newton(z, L, 0.0, vtol, sol.newton_iterations);
  double done = 0.0, step = 0.01;
  while (err < 1e-9 && done < zeta) {
    const double next = std::min(zeta, done + step);
    Eigen::VectorXd trial = z;
    const double e = newton(trial, L, next, vtol, sol.newton_iterations);
    if (e < 1e-9) {
      z = trial;
      done = next;
      err = e;
      step = std::min(0.02, step * 1.5);
    } else if ((step *= 0.5) < 1e-5) {
      err = e;
      break;
    }
  }
  if (!(err < 1e-9))
    return no_solution("Newton did not converge beyond zeta = " + format_number(done) +
                       " (max constraint error " + format_number(err) + ")");
  sol.max_constraint_error = err;

  // Check everything the shaper promises before returning it.
  const double w_m = rad_per_s(frequency_hz);
  std::vector<Impulse> imps;
  for (int i = 0; i < L.n; ++i) {
    const double tau = i == 0 ? 0.0 : z(L.n + i - 1);
    if (!(z(i) > 0.0)) return no_solution("solution has a non-positive amplitude");
    if (i > 0 && !(tau > (i == 1 ? 0.0 : z(L.n + i - 2))))
      return no_solution("solution has impulse times out of order");
    imps.push_back({tau / w_m, z(i)});
  }
  for (int j = 0; j < L.zeros; ++j) sol.zero_ratios.push_back(z(2 * L.n - 1 + j));
  for (int j = 0; j < L.humps; ++j) sol.hump_ratios.push_back(z(2 * L.n - 1 + L.zeros + j));
  std::sort(sol.zero_ratios.begin(), sol.zero_ratios.end());
  std::sort(sol.hump_ratios.begin(), sol.hump_ratios.end());
  // Interlacing: every feature distinct, zeros and humps alternate, modelling frequency in the middle.
  std::vector<std::pair<double, bool>> all;
  for (double r : sol.zero_ratios) all.push_back({r, true});
  for (double r : sol.hump_ratios) all.push_back({r, false});
  all.push_back({1.0, L.zero_at_model});
  std::sort(all.begin(), all.end());
  for (std::size_t i = 1; i < all.size(); ++i)
    if (!(all[i].first > all[i - 1].first + 1e-6) || all[i].second == all[i - 1].second)
      return no_solution("solution's zeros and humps do not interlace");
  if (!all.front().second || !all.back().second)
    return no_solution("solution's outermost features are not zeros");
  ImpulseSequence seq(std::move(imps));
  const double lo = all.front().first, hi = all.back().first;
  for (int k = 0; k <= 2000; ++k) {
    const double r = lo + (hi - lo) * k / 2000.0;
    if (residual_vibration(seq, r * frequency_hz, zeta) > vtol * (1 + 1e-6) + 1e-12)
      return no_solution("solution's residual exceeds vtol between its outer zeros");
  }
  sol.sequence = std::move(seq);
  return sol;
}

}  // namespace quell::shaping
