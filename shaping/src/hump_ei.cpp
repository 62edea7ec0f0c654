#include "quell/shaping/hump_ei.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "quell/core/validate.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/closed_form.hpp"
#include "quell/shaping/square_solver.hpp"

namespace quell::shaping {

Expected<HumpEiSolution> solve_hump_ei(int humps, double frequency_hz, double zeta, double vtol,
                                       SolverStart start_from) {
  constexpr const char* kWhere = "shaping::solve_hump_ei";
  if (humps < 1 || humps > kMaxHumps)
    fail_input(kWhere, "humps = " + std::to_string(humps) + " must be in [1, " +
                           std::to_string(kMaxHumps) + "]");
  require_positive(kWhere, "frequency_hz", frequency_hz, "Hz");
  require_damping(kWhere, "zeta", zeta);
  require_in_range(kWhere, "vtol", vtol, 0.0, false, 1.0, false);

  const auto q = static_cast<std::size_t>(humps);
  const ImpulseSequence start = ei_multi_hump_undamped(frequency_hz, vtol, humps);
  // Off-model features, from the undamped closed form's Chebyshev roots and extrema.
  const HumpFeatures feats = ei_multi_hump_features(vtol, humps);
  if (feats.lower.size() != q)
    return no_solution("could not locate the undamped zeros and humps to start from");
  SquareProblem p;
  p.impulses = q + 2;
  p.at_model = humps % 2 == 0 ? ModelCondition::kZero : ModelCondition::kHump;
  p.vtol = vtol;
  SquareState s0;
  s0.impulses = start.impulses();
  for (std::size_t j = 0; j < q; ++j)
    for (double r : {feats.lower[j], 2.0 - feats.lower[j]})
      (feats.lower_is_zero[j] ? s0.zero_ratios : s0.hump_ratios).push_back(r);
  p.free_zeros = s0.zero_ratios.size();
  p.free_humps = s0.hump_ratios.size();

  // Check everything the shaper promises before returning it.
  auto verify = [&](const SquareSolution& solved) -> Expected<HumpEiSolution> {
    const SquareState& st = solved.state;
    for (std::size_t i = 0; i < st.impulses.size(); ++i) {
      if (!(st.impulses[i].amplitude > 0.0))
        return no_solution("solution has a non-positive amplitude");
      if (i > 0 && !(st.impulses[i].time_s > st.impulses[i - 1].time_s))
        return no_solution("solution has impulse times out of order");
    }
    HumpEiSolution sol;
    sol.zero_ratios = st.zero_ratios;
    sol.hump_ratios = st.hump_ratios;
    std::sort(sol.zero_ratios.begin(), sol.zero_ratios.end());
    std::sort(sol.hump_ratios.begin(), sol.hump_ratios.end());
    std::vector<std::pair<double, bool>> all;  // (ratio, is zero)
    for (double r : sol.zero_ratios) all.push_back({r, true});
    for (double r : sol.hump_ratios) all.push_back({r, false});
    all.push_back({1.0, p.at_model == ModelCondition::kZero});
    std::sort(all.begin(), all.end());
    for (std::size_t i = 1; i < all.size(); ++i)
      if (!(all[i].first > all[i - 1].first + 1e-6) || all[i].second == all[i - 1].second)
        return no_solution("solution's zeros and humps do not interlace");
    if (!all.front().second || !all.back().second || !(all.front().first > 0.0))
      return no_solution("solution's outermost features are not zeros");
    ImpulseSequence seq(st.impulses);
    // The humps sit at V by construction; a scan between the outer zeros catches any other
    // peak above V (a wrong root).
    const double lo = all.front().first, hi = all.back().first;
    constexpr std::size_t kScan = 400;
    std::array<double, kScan + 1> res{};
    residual_vibration_grid(seq, frequency_hz * lo, frequency_hz * hi, res.size(), zeta,
                            res.data());
    for (double v : res)
      if (v > vtol * (1 + 1e-6) + 1e-12)
        return no_solution("solution's residual exceeds vtol between its outer zeros");
    sol.sequence = std::move(seq);
    sol.max_constraint_error = solved.max_equation_error;
    sol.newton_iterations = solved.newton_iterations;
    return sol;
  };

  // Newton straight at the requested damping (warm start: the undamped solution, or for one
  // hump the report's Eq. 22 fit); if that fails or lands on another root, continuation in zeta.
  // (Only for one hump: from the undamped start, a direct Newton step at high damping tends
  // to land on other roots for Q >= 2, and continuation is faster there.)
  if (zeta > 0.0 && start_from == SolverStart::kWarm && humps == 1) {
    SquareState warm = s0;
    if (humps == 1) warm.impulses = ei_fit(frequency_hz, zeta, vtol).impulses();
    if (auto direct = solve_square(p, frequency_hz, zeta, warm)) {
      if (auto ok = verify(*direct)) return ok;
    }
  }
  auto solved = continue_in_zeta(p, frequency_hz, 0.0, zeta, s0);
  if (solved)
    if (auto ok = verify(*solved)) return ok;
  // A continuation step can land on another root (verify refuses it; which steps do moves
  // with rounding at high damping for Q >= 2): once more in steps a fifth as long.
  if (zeta > 0.0)
    if (auto fine = continue_in_zeta(p, frequency_hz, 0.0, zeta, s0, 0.2)) return verify(*fine);
  if (!solved) return no_solution(solved.error().reason);
  return verify(*solved);
}

}  // namespace quell::shaping
