#include "quell/shaping/hump_ei.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "quell/core/validate.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/closed_form.hpp"
#include "quell/shaping/square_solver.hpp"

namespace quell::shaping {

Expected<HumpEiSolution> solve_hump_ei(int humps, double frequency_hz, double zeta, double vtol) {
  constexpr const char* kWhere = "shaping::solve_hump_ei";
  if (humps < 1 || humps > kMaxHumps)
    fail_input(kWhere, "humps = " + std::to_string(humps) + " must be in [1, " +
                           std::to_string(kMaxHumps) + "]");
  require_positive(kWhere, "frequency_hz", frequency_hz, "Hz");
  require_damping(kWhere, "zeta", zeta);
  require_in_range(kWhere, "vtol", vtol, 0.0, false, 1.0, false);

  const auto q = static_cast<std::size_t>(humps);
  const ImpulseSequence start = ei_multi_hump_undamped(frequency_hz, vtol, humps);
  // Off-model features per side: Q of them, alternating, hump first for even Q.
  std::vector<double> lower, upper;
  sensitivity_features(start, frequency_hz, 0.0, q, lower, upper);
  if (lower.size() != q || upper.size() != q)
    return no_solution("could not locate the undamped zeros and humps to start from");
  SquareProblem p;
  p.impulses = q + 2;
  p.at_model = humps % 2 == 0 ? ModelCondition::kZero : ModelCondition::kHump;
  p.vtol = vtol;
  SquareState s0;
  s0.impulses = start.impulses();
  for (const auto* list : {&lower, &upper})
    for (std::size_t j = 0; j < q; ++j) {
      const bool is_zero = (humps % 2 == 1) ? (j % 2 == 0) : (j % 2 == 1);
      (is_zero ? s0.zero_ratios : s0.hump_ratios).push_back((*list)[j]);
    }
  p.free_zeros = s0.zero_ratios.size();
  p.free_humps = s0.hump_ratios.size();

  auto solved = continue_in_zeta(p, frequency_hz, 0.0, zeta, s0);
  if (!solved) return no_solution(solved.error().reason);
  const SquareState& st = solved->state;

  // Check everything the shaper promises before returning it.
  for (std::size_t i = 0; i < st.impulses.size(); ++i) {
    if (!(st.impulses[i].amplitude > 0.0)) return no_solution("solution has a non-positive amplitude");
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
  const double lo = all.front().first, hi = all.back().first;
  for (int k = 0; k <= 2000; ++k) {
    const double r = lo + (hi - lo) * k / 2000.0;
    if (residual_vibration(seq, r * frequency_hz, zeta) > vtol * (1 + 1e-6) + 1e-12)
      return no_solution("solution's residual exceeds vtol between its outer zeros");
  }
  sol.sequence = std::move(seq);
  sol.max_constraint_error = solved->max_equation_error;
  sol.newton_iterations = solved->newton_iterations;
  return sol;
}

}  // namespace quell::shaping
