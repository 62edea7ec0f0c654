#include "quell/shaping/multi_mode.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/square_solver.hpp"

namespace quell::shaping {

namespace {
void validate_pair(const char* where, double f1, double f2) {
  require_positive(where, "f1_hz", f1, "Hz");
  require_positive(where, "f2_hz", f2, "Hz");
}
}  // namespace

ImpulseSequence two_mode_zvd_undamped(double f1_hz, double f2_hz) {
  validate_pair("shaping::two_mode_zvd_undamped", f1_hz, f2_hz);
  const double dt = 1.0 / (f1_hz + f2_hz);
  const double c = std::cos(kTwoPi * f1_hz * dt);
  const double a1 = 1.0 / (4 * (1 - c) * (1 - c));
  const double a2 = -c / ((1 - c) * (1 - c));
  const double a3 = 1 - 2 * (a1 + a2);
  return ImpulseSequence({{0.0, a1}, {dt, a2}, {2 * dt, a3}, {3 * dt, a2}, {4 * dt, a1}});
}

ImpulseSequence two_mode_zv_undamped(double f1_hz, double f2_hz) {
  validate_pair("shaping::two_mode_zv_undamped", f1_hz, f2_hz);
  const double dt = 1.0 / (f1_hz + f2_hz);
  const double s = std::pow(std::sin(kPi * f1_hz * dt), 2);
  return ImpulseSequence({{0.0, 1 / (4 * s)}, {dt, (2 * s - 1) / (2 * s)}, {2 * dt, 1 / (4 * s)}});
}

ImpulseSequence two_mode_zvd_fit(const Mode& a, const Mode& b) {
  const double lo = std::min(a.frequency_hz, b.frequency_hz),
               hi = std::max(a.frequency_hz, b.frequency_hz);
  validate_pair("shaping::two_mode_zvd_fit", lo, hi);
  const double r = hi / lo, z = 0.5 * (a.zeta + b.zeta), td = 1.0 / lo;
  const double r2 = r * r, z2 = z * z;
  const double a1 = .1033 - .0899 * r + .0459 * r2 + .2465 * z + .2411 * r * z + .0155 * r2 * z;
  const double a2 = .0446 + .2903 * r - .1005 * r2 + 1.5768 * z - .9519 * r * z + .2216 * r2 * z;
  const double a3 = .7030 - .3964 * r + .1076 * r2 - 1.4736 * z + 1.5214 * r * z - .4604 * r2 * z;
  const double a4 = .0451 + .2846 * r - .0982 * r2 + .3336 * z - 1.4657 * r * z + .4953 * r2 * z;
  const double a5 = .1037 - .0884 * r + .0452 * r2 - .6813 * z + .6529 * r * z - .2714 * r2 * z;
  const double t2 = (.753 - .306 * r + .047 * r2 + 2.017 * z - 2.694 * r * z + .889 * r2 * z -
                     12.796 * z2 + 16.342 * r * z2 - 4.860 * r2 * z2) *
                    td;
  const double t3 = (1.453 - .551 * r + .0788 * r2 - .143 * z + .232 * r * z - .0599 * r2 * z +
                     3.687 * z2 - 4.543 * r * z2 + 1.519 * r2 * z2) *
                    td;
  const double t4 = (2.208 - .858 * r + .127 * r2 + 2.052 * z - 2.662 * r * z + .857 * r2 * z -
                     9.054 * z2 + 12.045 * r * z2 - 3.561 * r2 * z2) *
                    td;
  const double t5 = (2.908 - 1.102 * r + .158 * r2 + .757 * z - .821 * r * z + .205 * r2 * z +
                     5.150 * z2 - 6.010 * r * z2 + 2.001 * r2 * z2) *
                    td;
  return ImpulseSequence({{0.0, a1}, {t2, a2}, {t3, a3}, {t4, a4}, {t5, a5}});
}

Expected<MultiModeSolution> solve_two_mode_direct(const Mode& a, const Mode& b, int derivatives) {
  constexpr const char* kWhere = "shaping::solve_two_mode_direct";
  require_positive(kWhere, "modes[0].frequency_hz", a.frequency_hz, "Hz");
  require_positive(kWhere, "modes[1].frequency_hz", b.frequency_hz, "Hz");
  require_damping(kWhere, "modes[0].zeta", a.zeta);
  require_damping(kWhere, "modes[1].zeta", b.zeta);
  if (derivatives != 0 && derivatives != 1)
    fail_input(kWhere,
               "derivatives = " + std::to_string(derivatives) + " must be 0 (ZV) or 1 (ZVD)");
  if (std::abs(a.frequency_hz - b.frequency_hz) <= 1e-9 * a.frequency_hz)
    fail_input(kWhere, "the two modes have the same frequency; design a single-mode shaper");
  const Mode& lo = a.frequency_hz < b.frequency_hz ? a : b;
  const Mode& hi = a.frequency_hz < b.frequency_hz ? b : a;
  SquareProblem p;
  p.impulses = derivatives == 1 ? 5 : 3;
  p.at_model = ModelCondition::kZero;
  p.model_derivatives = derivatives;
  p.extra_modes = {{hi.frequency_hz / lo.frequency_hz, hi.zeta, derivatives}};
  // The modelling mode carries the low mode's damping; the extra mode its own.
  const ImpulseSequence undamped = derivatives == 1
                                       ? two_mode_zvd_undamped(lo.frequency_hz, hi.frequency_hz)
                                       : two_mode_zv_undamped(lo.frequency_hz, hi.frequency_hz);
  std::vector<SquareState> starts;
  if (lo.zeta == 0.0 && hi.zeta == 0.0) {
    starts.push_back({undamped.impulses(), {}, {}});
  } else if (derivatives == 1) {
    starts.push_back({two_mode_zvd_fit(lo, hi).impulses(), {}, {}});
  }
  Expected<SquareSolution> solved = no_solution("no start converged");
  for (const SquareState& s : starts) {
    solved = solve_square(p, lo.frequency_hz, lo.zeta, s);
    if (solved) break;
  }
  if (!solved) {
    // Continuation: scale both dampings together from 0.
    const Homotopy path{[&](double lam) {
                          SquareProblem q = p;
                          q.extra_modes[0].zeta = lam * hi.zeta;
                          return q;
                        },
                        [&](double lam) { return lam * lo.zeta; }};
    auto cont = continue_along(path, lo.frequency_hz, {undamped.impulses(), {}, {}});
    if (!cont) return no_solution("continuation in damping: " + cont.error().reason);
    solved = *cont;
  }
  const auto& imps = solved->state.impulses;
  for (std::size_t i = 0; i < imps.size(); ++i) {
    if (!(imps[i].amplitude > 0.0))
      return no_solution(
          "the direct two-mode solution has a negative impulse (amplitudes must be >= 0; "
          "the undamped ZVD sequence turns negative for f2/f1 > 3): use convolution");
    if (i > 0 && !(imps[i].time_s > imps[i - 1].time_s))
      return no_solution("solution has impulse times out of order");
  }
  ImpulseSequence seq(imps);
  for (const Mode& m : {lo, hi})
    if (residual_vibration(seq, m.frequency_hz, m.zeta) > 1e-9)
      return no_solution("solution leaves vibration at " + format_number(m.frequency_hz) + " Hz");
  return MultiModeSolution{seq, solved->max_equation_error, solved->newton_iterations};
}

Expected<MultiModeSolution> solve_multi_mode_direct(const std::vector<Mode>& modes,
                                                    int derivatives) {
  constexpr const char* kWhere = "shaping::solve_multi_mode_direct";
  if (modes.size() < 2)
    fail_input(kWhere, "modes has " + std::to_string(modes.size()) + " mode(s); give at least 2");
  if (modes.size() == 2) return solve_two_mode_direct(modes[0], modes[1], derivatives);
  if (derivatives != 0 && derivatives != 1)
    fail_input(kWhere,
               "derivatives = " + std::to_string(derivatives) + " must be 0 (ZV) or 1 (ZVD)");
  std::vector<Mode> sorted = modes;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    require_positive(kWhere, "modes[" + std::to_string(i) + "].frequency_hz",
                     sorted[i].frequency_hz, "Hz");
    require_damping(kWhere, "modes[" + std::to_string(i) + "].zeta", sorted[i].zeta);
  }
  std::sort(sorted.begin(), sorted.end(),
            [](const Mode& x, const Mode& y) { return x.frequency_hz < y.frequency_hz; });
  for (std::size_t i = 1; i < sorted.size(); ++i)
    if (sorted[i].frequency_hz - sorted[i - 1].frequency_hz <= 1e-9 * sorted[i].frequency_hz)
      fail_input(kWhere, "two modes have the same frequency (" +
                             format_number(sorted[i].frequency_hz) + " Hz); give distinct modes");
  const Mode& lo = sorted.front();
  const std::size_t m = sorted.size();
  const std::size_t n = derivatives == 1 ? 2 * m + 1 : m + 1;
  SquareProblem p;
  p.impulses = n;
  p.at_model = ModelCondition::kZero;
  p.model_derivatives = derivatives;
  for (std::size_t i = 1; i < m; ++i)
    p.extra_modes.push_back({sorted[i].frequency_hz / lo.frequency_hz, 0.0, derivatives});
  double periods = 0.0;
  for (const Mode& x : sorted) periods += 1.0 / x.frequency_hz;
  const bool damped =
      std::any_of(sorted.begin(), sorted.end(), [](const Mode& x) { return x.zeta > 0.0; });
  // A direct solution is only worth having when it is shorter than the convolved shapers.
  double convolved = 0.0;
  for (const Mode& x : sorted)
    convolved += (derivatives == 1 ? 1.0 : 0.5) * damped_period_s(x.frequency_hz, x.zeta);
  const auto acceptable = [&](const SquareState& st) {
    if (!(st.impulses.back().time_s < convolved)) return false;
    for (std::size_t i = 0; i < st.impulses.size(); ++i) {
      if (!(st.impulses[i].amplitude > 0.0)) return false;
      if (i > 0 && !(st.impulses[i].time_s > st.impulses[i - 1].time_s)) return false;
    }
    return st.impulses[0].time_s == 0.0;
  };
  // Undamped solutions from every start (the system has several isolated solutions; the
  // shortest with positive amplitudes is wanted).
  std::vector<SquareSolution> found;
  for (int k = 0; k <= 34; ++k) {
    const double length = (0.3 + 0.05 * k) * periods;
    SquareState start;
    double binomial = 1.0;
    for (std::size_t i = 0; i < n; ++i) {
      start.impulses.push_back({length * static_cast<double>(i) / static_cast<double>(n - 1),
                                binomial / std::pow(2.0, static_cast<double>(n - 1))});
      binomial = binomial * static_cast<double>(n - 1 - i) / static_cast<double>(i + 1);
    }
    auto und = solve_square(p, lo.frequency_hz, 0.0, start);
    if (!und || !acceptable(und->state)) continue;
    found.push_back(*und);
  }
  std::sort(found.begin(), found.end(), [](const SquareSolution& x, const SquareSolution& y) {
    return x.state.impulses.back().time_s < y.state.impulses.back().time_s;
  });
  // Shortest first, continued in damping when the modes are damped.
  std::optional<SquareSolution> best;
  for (const SquareSolution& und : found) {
    if (!damped) {
      best = und;
      break;
    }
    const Homotopy path{[&](double lam) {
                          SquareProblem q = p;
                          for (std::size_t i = 1; i < m; ++i)
                            q.extra_modes[i - 1].zeta = lam * sorted[i].zeta;
                          return q;
                        },
                        [&](double lam) { return lam * lo.zeta; }};
    auto cont = continue_along(path, lo.frequency_hz, und.state);
    if (cont && acceptable(cont->state)) {
      best = *cont;
      break;
    }
  }
  if (!best)
    return no_solution("no start led to a direct " + std::to_string(m) +
                       "-mode solution with positive amplitudes shorter than the convolved "
                       "shapers (" +
                       format_number(convolved) + " s); use convolution");
  ImpulseSequence seq(best->state.impulses);
  for (const Mode& x : sorted) {
    if (residual_vibration(seq, x.frequency_hz, x.zeta) > 1e-9)
      return no_solution("solution leaves vibration at " + format_number(x.frequency_hz) + " Hz");
    if (derivatives == 1 && vibration_derivative(seq, x.frequency_hz, x.zeta, 1) > 1e-9)
      return no_solution("solution misses the derivative at " + format_number(x.frequency_hz) +
                         " Hz");
  }
  return MultiModeSolution{seq, best->max_equation_error, best->newton_iterations};
}

}  // namespace quell::shaping
