#include "quell/shaping/negative.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <optional>
#include <string>

#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/square_solver.hpp"

namespace quell::shaping {

namespace {

using Fit = std::array<double, 3>;  // c0 + c1 zeta + c2 zeta^2 (times T_d)

// Table 1 (negative ZV): t2, t3 for P = 1, 2, 3.
constexpr std::array<std::array<Fit, 2>, 3> kTable1{{
    {{{0.20963, 0.22433, 0.0}, {0.29027, 0.08865, 0.02646}}},
    {{{0.12929, 0.09393, -0.06204}, {0.20975, 0.02418, -0.07474}}},
    {{{0.10089, 0.05976, -0.05376}, {0.17420, 0.01145, -0.07317}}},
}};
// Table 2 (negative ZVD): t2..t5. P = 1, t5: the text prints "- 0.06008 zeta^2"; the solved
// shapers follow + 0.06008 to 1e-4 T_d over zeta in [0, 0.25] and the printed sign drifts to
// 5e-3 T_d at zeta = 0.2, so the minus is taken as an OCR error (tests/shaping/test_negative.cpp).
constexpr std::array<std::array<Fit, 4>, 3> kTable2{{
    {{{0.15236, 0.23230, 0.09745},
      {0.27750, 0.10237, -0.00612},
      {0.63139, 0.33716, -0.07724},
      {0.67903, 0.18179, 0.06008}}},
    {{{0.11700, 0.15424, 0.03449},
      {0.26041, 0.11899, -0.05910},
      {0.49378, 0.15092, -0.25380},
      {0.56273, 0.04255, -0.19898}}},
    {{{0.10022, 0.11695, 0.00246},
      {0.24352, 0.10877, -0.08790},
      {0.44109, 0.11059, -0.23127},
      {0.51155, 0.02121, -0.20054}}},
}};
// Table 3 (negative EI, V = 5%).
constexpr std::array<std::array<Fit, 4>, 3> kTable3{{
    {{{0.15687, 0.24004, 0.20367},
      {0.28151, 0.10650, 0.09280},
      {0.63431, 0.33886, -0.12776},
      {0.68414, 0.18236, 0.00839}}},
    {{{0.11955, 0.16127, 0.05206},
      {0.26356, 0.12551, -0.03963},
      {0.49804, 0.15508, -0.24101},
      {0.56866, 0.04558, -0.18732}}},
    {{{0.10219, 0.12192, 0.01197},
      {0.24639, 0.11404, -0.07655},
      {0.44526, 0.11468, -0.22230},
      {0.51719, 0.02439, -0.19225}}},
}};
// Table 4 (negative EI, V = 10%).
constexpr std::array<std::array<Fit, 4>, 3> kTable4{{
    {{{0.16136, 0.24772, 0.31367},
      {0.28547, 0.11044, 0.19967},
      {0.63719, 0.33687, -0.14612},
      {0.68919, 0.17941, -0.01215}}},
    {{{0.12207, 0.16808, 0.07038},
      {0.26661, 0.13190, -0.019712},
      {0.50210, 0.15873, -0.22743},
      {0.57439, 0.04813, -0.17499}}},
    {{{0.10412, 0.12667, 0.02201},
      {0.24916, 0.11908, -0.06480},
      {0.44925, 0.11835, -0.21300},
      {0.52261, 0.02720, -0.18377}}},
}};

double eval(const Fit& c, double z) {
  return c[0] + c[1] * z + c[2] * z * z;
}

void validate(const char* where, double frequency_hz, double zeta, double peak) {
  require_positive(where, "frequency_hz", frequency_hz, "Hz");
  require_damping(where, "zeta", zeta);
  require_positive(where, "peak", peak);
}

// NEGEI.gms's power-law initial guesses, in damped periods.
std::vector<double> gams_guess(double zeta, double peak) {
  auto g = [&](double a, double b, double c, double d, double e) {
    return (a + b * zeta) * std::exp(-(c + d * zeta + e * zeta * zeta) * std::log(peak));
  };
  return {0.0, g(0.15048, 0.26755, 0.37191, 0.34711, 0.075744),
          g(0.28746, 0.12505, 0.1618, 0.01035, 0.23769),
          g(0.61213, 0.20742, 0.28491, 0.15455, 0.07634),
          g(0.70002, 0.08883, 0.24135, 0.10405, 0.17039)};
}

// An EI's two free zeros lie on either side of the modelling frequency (ConstrainedProblem::
// zeros_around_mode); other families have none.
bool zeros_around_mode(const std::vector<double>& zero_ratios) {
  return zero_ratios.empty() || (zero_ratios.size() == 2 && zero_ratios[0] > 0.0 &&
                                 zero_ratios[0] < 1.0 && zero_ratios[1] > 1.0);
}

Expected<NegativeSolution> finish(const SquareProblem& p, const SquareSolution& s,
                                  double frequency_hz, double zeta, double peak, bool check_peak) {
  const auto& imps = s.state.impulses;
  for (std::size_t i = 1; i < imps.size(); ++i)
    if (!(imps[i].time_s > imps[i - 1].time_s))
      return no_solution("solution has impulse times out of order");
  if (!(imps[0].time_s == 0.0)) return no_solution("solution does not start at t = 0");
  ImpulseSequence seq(imps);
  // Independent verification in physical terms.
  const double v_model = residual_vibration(seq, frequency_hz, zeta);
  if (p.at_model == ModelCondition::kZero && v_model > 1e-9)
    return no_solution("solution leaves vibration " + format_number(v_model) + " at the mode");
  if (p.at_model == ModelCondition::kHump && std::abs(v_model - p.vtol) > 1e-9)
    return no_solution("solution's vibration at the mode is " + format_number(v_model));
  // Newton can also land where both zeros coincide below the mode (the two zero conditions
  // then one, P 2.89 at zeta 0.024): no EI, whose hump lies between its zeros.
  if (!zeros_around_mode(s.state.zero_ratios))
    return no_solution("solution's zeros do not lie on either side of the mode");
  for (double r : s.state.zero_ratios) {
    if (!(r > 0.0)) return no_solution("solution has a zero at a non-positive frequency");
    if (residual_vibration(seq, r * frequency_hz, zeta) > 1e-9)
      return no_solution("solution misses a zero");
  }
  if (check_peak) {
    double partial = 0.0;
    for (const Impulse& i : seq.impulses()) {
      partial += i.amplitude;
      if (partial > peak * (1 + 1e-12)) return no_solution("a partial sum exceeds the peak P");
    }
  }
  NegativeSolution out{seq, s.state.zero_ratios, s.max_equation_error, s.newton_iterations, {}};
  return out;
}

// Partial sums A_1 + ... + A_{j+1} of a sequence's amplitudes, j = 0..n-2 (the last sum is
// the unity gain).
std::vector<double> partial_sums(const std::vector<Impulse>& imps) {
  std::vector<double> out;
  double sum = 0.0;
  for (std::size_t j = 0; j + 1 < imps.size(); ++j) out.push_back(sum += imps[j].amplitude);
  return out;
}

// Newton iterations per active set: a right set converges in a few; a wrong one is dropped.
constexpr int kIterations = 14;
// SQP iterations per start of the limited fast path (solve_min_length_sqp).
constexpr int kSqpIterations = 25;

// The rows of the limited negative shaper's active set beside the family's equations (always
// held): limits at their level (indices into the limits) and partial sums at +-P.
struct LimitedRows {
  std::vector<std::size_t> limits;
  std::vector<ActivePartialSum> sums;
};

// One run of the active-set loop of the limited negative shaper from `state`: solve, let the
// row with a negative multiplier leave, let the most violated limit or partial sum join, until
// a point meets every limit (<= level + 1e-11) and partial sum (|sum| <= P (1 + 1e-12)) with
// ordered times and every inequality row's multiplier >= 0. `rows` is left at the settled
// set. Empty when it does not settle (a repeated set, a failed solve, too many rows).
std::optional<ActiveSetSolution> limited_active_from(const SquareProblem& family,
                                                     const std::vector<VibrationLimit>& limits,
                                                     double peak, double frequency_hz, double zeta,
                                                     SquareState state, LimitedRows& rows) {
  const std::size_t ke = equation_count(family), m = unknown_count(family);
  std::vector<std::size_t>& lim = rows.limits;
  std::vector<ActivePartialSum>& sums = rows.sums;
  std::vector<std::pair<std::vector<std::size_t>, std::vector<double>>> seen;  // cycle check
  for (int round = 0; round < 12; ++round) {
    std::vector<double> key;
    for (const ActivePartialSum& b : sums) key.push_back(b.sign * static_cast<double>(b.last + 1));
    std::sort(lim.begin(), lim.end());
    std::sort(key.begin(), key.end());
    if (std::find(seen.begin(), seen.end(), std::pair{lim, key}) != seen.end()) return std::nullopt;
    seen.emplace_back(lim, key);
    if (ke + lim.size() + sums.size() > m) return std::nullopt;
    ActiveSetProblem p;
    p.equalities = family;
    for (const std::size_t i : lim) p.at_level.push_back(limits[i]);
    p.partial_sums = sums;
    p.max_iterations = kIterations;
    // Every subset is tried and the shortest kept: a failing one is not worth a second solver
    // (with it the bench grid took 11 % more row evaluations, and no design changed).
    p.newton_after_descent = false;
    // Newton that crawls gives up too (the bench grid: 29 % fewer instructions, its lengths
    // unchanged, as over 600 random requests but one, which fell to SLSQP and got a shorter
    // shaper; quitting after one crawling KKT step lost the report's 7 Hz example).
    p.quit_when_crawling = true;
    auto sol = solve_active_set(p, frequency_hz, zeta, state);
    if (!sol) return std::nullopt;
    const auto& imps = sol->state.impulses;
    for (std::size_t i = 1; i < imps.size(); ++i)
      if (!(imps[i].time_s > imps[i - 1].time_s)) return std::nullopt;
    if (!zeros_around_mode(sol->state.zero_ratios)) return std::nullopt;
    state = sol->state;
    // Multipliers: the family's equations, then the limits, then the partial sums.
    double worst = -1e-9;
    std::size_t drop = lim.size() + sums.size();
    for (std::size_t j = 0; j < lim.size() + sums.size(); ++j)
      if (sol->multipliers[ke + j] < worst) {
        worst = sol->multipliers[ke + j];
        drop = j;
      }
    if (drop < lim.size()) {
      lim.erase(lim.begin() + static_cast<std::ptrdiff_t>(drop));
      continue;
    }
    if (drop < lim.size() + sums.size()) {
      sums.erase(sums.begin() + static_cast<std::ptrdiff_t>(drop - lim.size()));
      continue;
    }
    // The most violated constraint the rows leave out, in relative terms.
    const ImpulseSequence seq(imps);
    double excess = 0.0;
    std::optional<std::size_t> add_limit;
    std::optional<ActivePartialSum> add_sum;
    for (std::size_t i = 0; i < limits.size(); ++i) {
      const double e = residual_vibration(seq, limits[i].ratio * frequency_hz, limits[i].zeta) /
                           limits[i].level -
                       1.0;
      if (e > std::max(excess, 1e-11 / limits[i].level)) {
        excess = e;
        add_limit = i;
        add_sum.reset();
      }
    }
    const std::vector<double> ps = partial_sums(imps);
    for (std::size_t j = 0; j < ps.size(); ++j) {
      const double e = std::abs(ps[j]) / peak - 1.0;
      if (e > std::max(excess, 1e-12)) {
        excess = e;
        add_sum = ActivePartialSum{j, ps[j] > 0.0 ? 1.0 : -1.0, peak};
        add_limit.reset();
      }
    }
    if (!add_limit && !add_sum) return std::move(*sol);
    if (add_limit) lim.push_back(*add_limit);
    if (add_sum) sums.push_back(*add_sum);
  }
  return std::nullopt;
}

// The fast path of solve_negative_limited: the active-set loop (limited_active_from) from
// the unlimited shaper, its first rows the violated limits at their level and a subset of the
// partial sums the unlimited shaper holds at +-P. Every subset the unknowns leave room for
// (the empty one too) is tried straight at the levels asked and the shortest settled shaper
// wins; only when none settles is each subset held along a path of levels, moved
// geometrically from what the unlimited shaper leaves at each limit (t = 0, where it solves
// the rows) to the level asked (t = 1), then the loop at t = 1 (Newton straight onto a vertex
// far from the start diverges; the report's 7 Hz example needs this path).
std::optional<ActiveSetSolution> limited_active(const SquareProblem& family,
                                                const std::vector<VibrationLimit>& limits,
                                                double peak, double frequency_hz, double zeta,
                                                const SquareState& free) {
  const ImpulseSequence seq(free.impulses);
  LimitedRows first;
  std::vector<double> from(limits.size());
  for (std::size_t i = 0; i < limits.size(); ++i) {
    from[i] = residual_vibration(seq, limits[i].ratio * frequency_hz, limits[i].zeta);
    if (from[i] > limits[i].level) first.limits.push_back(i);
  }
  const std::vector<double> ps = partial_sums(free.impulses);
  for (std::size_t j = 0; j < ps.size(); ++j)
    if (std::abs(ps[j]) >= peak * (1.0 - 1e-9))
      first.sums.push_back({j, ps[j] > 0.0 ? 1.0 : -1.0, peak});
  const std::size_t count = equation_count(family) + first.limits.size() + first.sums.size();
  // Every subset of those partial sums the unknowns leave room for, the largest first and the
  // empty one last (the problem is not convex: from one first set the loop follows one local
  // optimum, and the SLSQP path it replaces keeps the shortest of several starts). Without
  // the empty set a random negative ZV request (P 2.38, a limit at 6.7 Hz) settled at a shaper
  // 52 % longer than SLSQP's, whose partial sums all lie inside +-P.
  std::vector<LimitedRows> tries;
  const std::size_t room =
      std::min(first.sums.size(),
               unknown_count(family) - std::min(unknown_count(family), count - first.sums.size()));
  const std::size_t k = first.sums.size();
  for (std::size_t size = room + 1; size-- > 0;)
    for (std::size_t mask = 0; mask < (std::size_t{1} << k); ++mask) {
      if (static_cast<std::size_t>(std::popcount(mask)) != size) continue;
      LimitedRows r{first.limits, {}};
      for (std::size_t j = 0; j < k; ++j)
        if ((mask >> j) & 1U) r.sums.push_back(first.sums[j]);
      tries.push_back(std::move(r));
    }
  // Straight to the levels asked from every first set; then each first set held along the
  // path to them (steps in t halved after a failure, empty below 1/64) and the loop at the end.
  std::optional<ActiveSetSolution> best;
  for (const LimitedRows& rows0 : tries) {
    LimitedRows rows = rows0;
    auto sol = limited_active_from(family, limits, peak, frequency_hz, zeta, free, rows);
    if (sol && (!best || sol->objective < best->objective)) best = std::move(sol);
  }
  if (best) return best;
  for (const LimitedRows& rows0 : tries) {
    ActiveSetProblem p;
    p.equalities = family;
    for (const std::size_t i : rows0.limits) p.at_level.push_back(limits[i]);
    p.partial_sums = rows0.sums;
    SquareState state = free;
    double t = 0.0, step = 0.25;
    while (t < 1.0 && step >= 1.0 / 64) {
      const double next = std::min(1.0, t + step);
      for (std::size_t j = 0; j < rows0.limits.size(); ++j) {
        const std::size_t i = rows0.limits[j];
        p.at_level[j].level = from[i] * std::pow(limits[i].level / from[i], next);
      }
      auto sol = solve_active_set(p, frequency_hz, zeta, state);
      if (!sol) {
        step *= 0.5;
        continue;
      }
      state = sol->state;
      t = next;
      step = std::min(0.5, 2.0 * step);
    }
    if (t < 1.0) continue;
    LimitedRows rows = rows0;
    if (auto sol = limited_active_from(family, limits, peak, frequency_hz, zeta, state, rows))
      return sol;
  }
  return std::nullopt;
}

}  // namespace

std::vector<double> negative_amplitudes(NegativeKind kind, double p) {
  if (kind == NegativeKind::kZv) return {p, -2 * p, p + 1};
  return {p, -2 * p, 2 * p, -2 * p, p + 1};
}

ImpulseSequence negative_zv_undamped(double frequency_hz, double peak) {
  constexpr const char* kWhere = "shaping::negative_zv_undamped";
  validate(kWhere, frequency_hz, 0.0, peak);
  if (peak < 0.5)
    fail_input(kWhere, "peak = " + format_number(peak) +
                           " must be >= 0.5 (Eq. 6 has no real solution below)");
  const double t = 1.0 / frequency_hz, p = peak;
  const double t2 = t / kTwoPi * std::acos((4 * p * p - 2 * p - 1) / (4 * p * p));
  const double t3 = t / kTwoPi * std::acos((2 * p * p - 2 * p - 1) / (2 * p * (p + 1)));
  return ImpulseSequence({{0.0, p}, {t2, -2 * p}, {t3, p + 1}});
}

std::optional<ImpulseSequence> negative_table_fit(NegativeKind kind, double frequency_hz,
                                                  double zeta, double peak, double vtol) {
  validate("shaping::negative_table_fit", frequency_hz, zeta, peak);
  const int pi = static_cast<int>(std::lround(peak));
  if (std::abs(peak - pi) > 1e-12 || pi < 1 || pi > 3) return std::nullopt;
  const double td = damped_period_s(frequency_hz, zeta);
  const auto amps = negative_amplitudes(kind, peak);
  std::vector<Impulse> imps{{0.0, amps[0]}};
  auto add = [&](const auto& fits) {
    for (std::size_t k = 0; k < fits.size(); ++k)
      imps.push_back({eval(fits[k], zeta) * td, amps[k + 1]});
  };
  const auto row = static_cast<std::size_t>(pi - 1);
  if (kind == NegativeKind::kZv)
    add(kTable1[row]);
  else if (kind == NegativeKind::kZvd)
    add(kTable2[row]);
  else if (std::abs(vtol - 0.05) < 1e-12)
    add(kTable3[row]);
  else if (std::abs(vtol - 0.10) < 1e-12)
    add(kTable4[row]);
  else
    return std::nullopt;
  return ImpulseSequence(imps);
}

Expected<NegativeSolution> solve_negative(NegativeKind kind, double frequency_hz, double zeta,
                                          double peak, double vtol, SolverStart start_from) {
  constexpr const char* kWhere = "shaping::solve_negative";
  validate(kWhere, frequency_hz, zeta, peak);
  if (kind == NegativeKind::kEi) require_in_range(kWhere, "vtol", vtol, 0.0, false, 1.0, false);
  if (kind == NegativeKind::kZv && peak < 0.5)
    fail_input(kWhere, "peak = " + format_number(peak) + " must be >= 0.5 for a negative ZV");
  SquareProblem p;
  p.fixed_amplitudes = negative_amplitudes(kind, peak);
  p.impulses = p.fixed_amplitudes.size();
  p.at_model = kind == NegativeKind::kEi ? ModelCondition::kHump : ModelCondition::kZero;
  p.model_derivatives = kind == NegativeKind::kZvd ? 1 : 0;
  p.vtol = vtol;
  p.free_zeros = kind == NegativeKind::kEi ? 2 : 0;

  // Starting points, best first: the table fit at this zeta, then the power-law guess, then
  // continuation in zeta from the undamped start.
  const double td = damped_period_s(frequency_hz, zeta);
  std::vector<SquareState> starts;
  auto with_zeros = [&](std::vector<Impulse> imps) {
    SquareState s;
    s.impulses = std::move(imps);
    if (kind == NegativeKind::kEi) {
      const double dw = std::atan(2 * std::sqrt(vtol) / (1 - vtol)) / kPi / (peak * (1 - zeta));
      s.zero_ratios = {1 - dw, 1 + dw};
    }
    return s;
  };
  if (auto fit = negative_table_fit(kind, frequency_hz, zeta, peak, vtol)) {
    starts.push_back(with_zeros(fit->impulses()));
  } else if (peak > 1.0) {
    // Between the tabulated peaks: the three table fits' times interpolated (Lagrange) in 1/P,
    // in which they are nearly linear, with this P's amplitudes; above P = 3 extrapolated the
    // same way. The power-law guess below missed the EI's basin at most such P and left it to
    // the homotopy (random P in [1, 3], zeta in [0, 0.1]: median 85 us; from this start 200 of
    // 200 converge at once; P 3-10: Newton iterations median 13 -> 4, the same answers).
    std::vector<ImpulseSequence> fits;
    for (const double node : {1.0, 2.0, 3.0})
      if (auto f = negative_table_fit(kind, frequency_hz, zeta, node, vtol))
        fits.push_back(std::move(*f));
    if (fits.size() == 3) {
      // Lagrange weights in u = 1/P of the nodes u_j = 1/(j + 1).
      const double u = 1.0 / peak;
      double weight[3];
      for (int j = 0; j < 3; ++j) {
        weight[j] = 1.0;
        for (int k = 0; k < 3; ++k)
          if (k != j) weight[j] *= (u - 1.0 / (k + 1)) / (1.0 / (j + 1) - 1.0 / (k + 1));
      }
      std::vector<Impulse> imps;
      for (std::size_t i = 0; i < fits[0].size(); ++i) {
        double t = 0.0;
        for (int j = 0; j < 3; ++j) t += weight[j] * fits[static_cast<std::size_t>(j)][i].time_s;
        imps.push_back({t, p.fixed_amplitudes[i]});
      }
      starts.push_back(with_zeros(imps));
    }
  }
  if (kind == NegativeKind::kZv) {
    if (zeta == 0.0)
      starts.push_back(with_zeros(negative_zv_undamped(frequency_hz, peak).impulses()));
  } else {
    const auto g = gams_guess(zeta, peak);
    std::vector<Impulse> imps;
    for (std::size_t i = 0; i < 5; ++i) imps.push_back({g[i] * td, p.fixed_amplitudes[i]});
    starts.push_back(with_zeros(imps));
  }
  if (start_from == SolverStart::kCold) starts.clear();
  for (const SquareState& s : starts) {
    auto solved = solve_square(p, frequency_hz, zeta, s);
    if (solved) {
      auto done = finish(p, *solved, frequency_hz, zeta, peak, true);
      if (done) return done;
    }
  }
  // Homotopy from the nearest tabulated shaper (P in {1, 2, 3}, V in {0.05, 0.1}) at this
  // damping, moving P and V together to the request; steps halved on failure.
  const double p0 = std::clamp(std::round(peak), 1.0, 3.0);
  const double v0 = kind == NegativeKind::kEi ? (vtol < 0.075 ? 0.05 : 0.10) : vtol;
  auto base = negative_table_fit(kind, frequency_hz, zeta, p0, v0);
  if (!base) return no_solution("no tabulated shaper to start the continuation from");
  const Homotopy path{[&](double lam) {
                        SquareProblem q = p;
                        q.fixed_amplitudes = negative_amplitudes(kind, p0 + lam * (peak - p0));
                        q.vtol = v0 + lam * (vtol - v0);
                        return q;
                      },
                      [zeta](double) { return zeta; }};
  SquareState guess;
  guess.impulses = base->impulses();
  if (kind == NegativeKind::kEi) {
    const double dw = std::atan(2 * std::sqrt(v0) / (1 - v0)) / kPi / (p0 * (1 - zeta));
    guess.zero_ratios = {1 - dw, 1 + dw};
  }
  auto solved = continue_along(path, frequency_hz, guess);
  if (!solved) return no_solution("continuation in P and V: " + solved.error().reason);
  return finish(path.problem(1.0), *solved, frequency_hz, zeta, peak, true);
}

Expected<NegativeSolution> solve_negative_limited(NegativeKind kind, double frequency_hz,
                                                  double zeta, double peak, double vtol,
                                                  const std::vector<ModeLimit>& limits,
                                                  BandSolver solver) {
  constexpr const char* kWhere = "shaping::solve_negative_limited";
  for (std::size_t i = 0; i < limits.size(); ++i) {
    const std::string at = "limits[" + std::to_string(i) + "]";
    require_positive(kWhere, at + ".frequency_hz", limits[i].frequency_hz, "Hz");
    require_damping(kWhere, at + ".zeta", limits[i].zeta);
    require_positive(kWhere, at + ".level", limits[i].level);
    if (std::abs(limits[i].frequency_hz / frequency_hz - 1.0) < 1e-6)
      fail_input(kWhere, at + ".frequency_hz = " + format_number(limits[i].frequency_hz) +
                             " Hz is the modelling frequency; a limit belongs to another mode");
  }
  auto free = solve_negative(kind, frequency_hz, zeta, peak, vtol);
  if (!free) return free;
  bool met = true;
  for (const ModeLimit& l : limits)
    met = met && residual_vibration(free->sequence, l.frequency_hz, l.zeta) <= l.level;
  if (met) return free;

  ConstrainedProblem c;
  SquareProblem& p = c.equalities;
  p.impulses = free->sequence.size();
  p.at_model = kind == NegativeKind::kEi ? ModelCondition::kHump : ModelCondition::kZero;
  p.model_derivatives = kind == NegativeKind::kZvd ? 1 : 0;
  p.vtol = vtol;
  p.free_zeros = kind == NegativeKind::kEi ? 2 : 0;
  for (const ModeLimit& l : limits)
    c.limits.push_back({l.frequency_hz / frequency_hz, l.zeta, l.level});
  c.peak = peak;
  c.zeros_around_mode = kind == NegativeKind::kEi;
  auto verified = [&](const SquareState& state, double error,
                      const char* by) -> Expected<NegativeSolution> {
    auto out = finish(p, SquareSolution{state, error, 0}, frequency_hz, zeta, peak, true);
    if (!out) return no_solution("with the vibration limits: " + out.error().reason);
    for (const double s : partial_sums(out->sequence.impulses()))
      if (s < -peak * (1 + 1e-12))
        return no_solution("with the vibration limits: a partial sum is below -P");
    for (const ModeLimit& l : limits)
      if (residual_vibration(out->sequence, l.frequency_hz, l.zeta) > l.level + 1e-9)
        return no_solution("with the vibration limits: the limit at " +
                           format_number(l.frequency_hz) + " Hz is missed");
    out->solver = by;
    return out;
  };
  // The unlimited shaper with its interior amplitudes (from the `from`-th, 0-based) scaled by
  // k: the starts of the local solvers below.
  auto scaled_start = [&](std::size_t from, double k) {
    SquareState start;
    start.impulses = free->sequence.impulses();
    start.zero_ratios = free->zero_ratios;
    for (std::size_t i = from; i + 1 < start.impulses.size(); ++i) start.impulses[i].amplitude *= k;
    return start;
  };
  std::optional<NegativeSolution> quick;  // the fast path's verified answer
  if (solver != BandSolver::kSlsqp) {
    // SQP from two of SLSQP's starts (the unlimited shaper, and its interior amplitudes scaled
    // by 0.85, from which the report's 7 Hz example reaches its shorter optimum), each point
    // then settled on the constraints its last subproblem held by the active-set loop, which
    // also checks the multipliers' signs; the shortest verified answer kept.
    // The verified answers so far: a later start that begins or comes within 0.3 of one stops
    // there (most 0.85 starts begin that near the first answer and are not run at all: the bench
    // grid's median limited negative EI design takes half the instructions; the 7 Hz example's
    // begins 1.1 away), and so does one that stays longer than the shortest near the
    // constraints (the EI's crawling second starts).
    std::vector<SquareState> reached;
    auto sqp_from = [&](double k) {
      auto sq =
          solve_min_length_sqp(c, frequency_hz, zeta, scaled_start(1, k), kSqpIterations, reached);
      if (!sq) return;
      LimitedRows rows{sq->active_limits, sq->active_sums};
      if (auto a = limited_active_from(p, c.limits, peak, frequency_hz, zeta, sq->state, rows))
        if (auto out = verified(a->state, a->max_equation_error, "sqp")) {
          reached.push_back(a->state);
          if (!quick || out->sequence.duration_s() < quick->sequence.duration_s())
            quick = std::move(*out);
        }
    };
    for (const double k : {1.0, 0.85}) sqp_from(k);
    // Neither settled (5 % of random requests): two more starts, scaled by 0.94 and 0.7, before
    // the subset search (over 1200 random requests they answer 33 of the 81 such, and the worst
    // answer against SLSQP's falls from +35 % to +4.8 %; SLSQP's from-the-third-impulse starts
    // added nothing).
    if (!quick)
      for (const double k : {0.94, 0.7}) sqp_from(k);
    // Still none: the active-set loop from the unlimited shaper's rows.
    if (!quick)
      if (auto a = limited_active(p, c.limits, peak, frequency_hz, zeta, scaled_start(1, 1.0)))
        if (auto out = verified(a->state, a->max_equation_error, "active-set"))
          quick = std::move(*out);
    if (quick && solver == BandSolver::kFast) return std::move(*quick);
  }
  // The problem is not convex: from the unlimited shaper SLSQP can stop in a longer local
  // optimum (negei P = 1, 7 Hz limit: +8.6% instead of the report's +6%). Starts with the
  // interior amplitudes scaled down lead into the other basins; the shortest verified wins.
  std::optional<ConstrainedSolution> best;
  std::string reason = "no start converged";
  const std::size_t n = free->sequence.size();
  for (std::size_t from = 1; from <= 2; ++from)
    for (const double k : {1.0, 0.97, 0.94, 0.91, 0.88, 0.85, 0.8}) {
      if (from + 1 >= n && k != 1.0) continue;  // nothing to scale
      auto one = solve_constrained(c, frequency_hz, zeta, scaled_start(from, k));
      if (!one) {
        reason = one.error().reason;
      } else if (!best || one->objective < best->objective) {
        best = std::move(*one);
      }
    }
  auto out = best ? verified(best->state, best->max_violation, "slsqp")
                  : no_solution("with the vibration limits: " + reason);
  // kThorough: the shorter of the two (the fast path's when they tie to 1e-12).
  if (quick && (!out || quick->sequence.duration_s() <= out->sequence.duration_s() * (1 + 1e-12)))
    return std::move(*quick);
  return out;
}

Expected<NegativeSolution> solve_umzv(double frequency_hz, double zeta) {
  validate("shaping::solve_umzv", frequency_hz, zeta, 1.0);
  SquareProblem p;
  p.fixed_amplitudes = {1.0, -1.0, 1.0};
  p.impulses = 3;
  SquareState s0;
  const double t = 1.0 / frequency_hz;
  s0.impulses = {{0.0, 1.0}, {t / 6, -1.0}, {t / 3, 1.0}};
  auto cont = continue_in_zeta(p, frequency_hz, 0.0, zeta, s0);
  if (!cont) return no_solution(cont.error().reason);
  return finish(p, *cont, frequency_hz, zeta, 1.0, true);
}

}  // namespace quell::shaping
