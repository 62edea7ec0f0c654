// The SQP designer (constrained.hpp solve_min_length_sqp): closed-form minimum-length
// shapers it must reach, its answers against KKT Newton on the active set it reports and
// against SLSQP from the same start over seeded limited negative requests, and its refusals.

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "quell/shaping/analysis.hpp"
#include "quell/shaping/constrained.hpp"
#include "quell/shaping/negative.hpp"
#include "quell_test/limited_requests.hpp"

namespace qs = quell::shaping;

namespace {

// The free-amplitude problem of a negative shaper with partial sums in [-P, P] and no limit:
// ZV (zero vibration at the mode) or ZVD (and zero slope), on `n` impulses.
qs::ConstrainedProblem negative_problem(std::size_t n, int derivatives, double peak) {
  qs::ConstrainedProblem c;
  c.equalities.impulses = n;
  c.equalities.at_model = qs::ModelCondition::kZero;
  c.equalities.model_derivatives = derivatives;
  c.peak = peak;
  return c;
}

// `s` with its times stretched by `t` and its interior amplitudes scaled by `a`.
qs::SquareState perturbed(const qs::ImpulseSequence& s, double t, double a) {
  qs::SquareState out;
  out.impulses = s.impulses();
  for (std::size_t i = 0; i < out.impulses.size(); ++i) {
    out.impulses[i].time_s *= t;
    if (i > 0 && i + 1 < out.impulses.size()) out.impulses[i].amplitude *= a;
  }
  return out;
}

}  // namespace

TEST(Sqp, ReachesTheTimeOptimalNegativeShapers) {
  // With free amplitudes and |partial sums| <= P the shortest ZV-type shapers are the negative
  // ones with amplitudes [P, -2P, ..., P + 1] (the report's time-optimal negative shapers):
  // from a perturbed start SQP lands on the undamped ZV's closed form (Eq. 6) and on the
  // square solver's damped ZVD.
  for (const double peak : {1.0, 1.5, 2.0}) {
    const std::string where = "P " + std::to_string(peak);
    const qs::ImpulseSequence zv = qs::negative_zv_undamped(1.0, peak);
    const auto a =
        qs::solve_min_length_sqp(negative_problem(3, 0, peak), 1.0, 0.0, perturbed(zv, 1.15, 0.8));
    ASSERT_TRUE(a.has_value()) << where << ": " << a.error().reason;
    EXPECT_LE(a->max_violation, 1e-10) << where;
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_NEAR(a->state.impulses[i].time_s, zv[i].time_s, 1e-9) << where << " impulse " << i;
      EXPECT_NEAR(a->state.impulses[i].amplitude, zv[i].amplitude, 1e-9) << where;
    }
    EXPECT_EQ(a->active_sums.size(), 2U) << where;  // both partial sums at +-P
    const auto zvd = qs::solve_negative(qs::NegativeKind::kZvd, 1.0, 0.05, peak);
    ASSERT_TRUE(zvd.has_value()) << zvd.error().reason;
    const auto b = qs::solve_min_length_sqp(negative_problem(5, 1, peak), 1.0, 0.05,
                                            perturbed(zvd->sequence, 1.1, 0.9));
    ASSERT_TRUE(b.has_value()) << where << ": " << b.error().reason;
    for (std::size_t i = 0; i < 5; ++i) {
      EXPECT_NEAR(b->state.impulses[i].time_s, zvd->sequence[i].time_s, 1e-9) << where;
      EXPECT_NEAR(b->state.impulses[i].amplitude, zvd->sequence[i].amplitude, 1e-9) << where;
    }
    EXPECT_LT(b->iterations, 40) << where;
  }
}

TEST(Sqp, AnswersWithTheLastNearlyConvergedIterateWhenCutShort) {
  // A run that fails after an iterate came within a step of 1e-3 and a violation of 1e-6 of
  // converging answers with that iterate (the caller settles and verifies it); one that never
  // came so near has no answer. Cut short by max_iterations: the last iterations before
  // convergence give the near point, close to the converged answer; the first give none.
  const auto zvd = qs::solve_negative(qs::NegativeKind::kZvd, 1.0, 0.05, 1.0);
  ASSERT_TRUE(zvd.has_value()) << zvd.error().reason;
  const qs::ConstrainedProblem c = negative_problem(5, 1, 1.0);
  const qs::SquareState start = perturbed(zvd->sequence, 1.1, 0.9);
  const auto full = qs::solve_min_length_sqp(c, 1.0, 0.05, start);
  ASSERT_TRUE(full.has_value()) << full.error().reason;
  ASSERT_GE(full->iterations, 4);
  const auto cut = qs::solve_min_length_sqp(c, 1.0, 0.05, start, full->iterations - 1);
  ASSERT_TRUE(cut.has_value()) << cut.error().reason;
  EXPECT_LE(cut->max_violation, 1e-6);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_NEAR(cut->state.impulses[i].time_s, full->state.impulses[i].time_s, 1e-3);
    EXPECT_NEAR(cut->state.impulses[i].amplitude, full->state.impulses[i].amplitude, 1e-3);
  }
  const auto early = qs::solve_min_length_sqp(c, 1.0, 0.05, start, 1);
  ASSERT_FALSE(early.has_value());
  EXPECT_NE(early.error().reason.find("did not converge"), std::string::npos)
      << early.error().reason;
}

TEST(Sqp, StopsNearAKnownPoint) {
  // A second start that falls into a first's basin stops there ("reaches a known point"), and
  // one that stays longer than a known point near the constraints gives up; a longer known
  // point elsewhere changes nothing.
  const qs::ImpulseSequence zv = qs::negative_zv_undamped(1.0, 1.0);
  const qs::ConstrainedProblem c = negative_problem(3, 0, 1.0);
  const auto first = qs::solve_min_length_sqp(c, 1.0, 0.0, perturbed(zv, 1.15, 0.8));
  ASSERT_TRUE(first.has_value()) << first.error().reason;
  // The second start, with one known point, and a copy of the first answer with its times scaled.
  auto second = [&](const qs::SquareState& known) {
    return qs::solve_min_length_sqp(c, 1.0, 0.0, perturbed(zv, 1.1, 0.85), 40, {known});
  };
  auto scaled = [&](double k) {
    qs::SquareState s = first->state;
    for (qs::Impulse& i : s.impulses) i.time_s *= k;
    return s;
  };
  const auto again = second(first->state);
  ASSERT_FALSE(again.has_value());
  EXPECT_NE(again.error().reason.find("reaches a known point"), std::string::npos)
      << again.error().reason;
  // A start within 0.3 of the known point (packed: w_m t, w_m = 2 pi rad/s here) is its basin's:
  // not run. The known point itself, started from, is no answer either.
  qs::SquareState near = first->state;
  near.impulses[1].time_s += 0.25 / (2 * std::numbers::pi);
  const auto at_start = qs::solve_min_length_sqp(c, 1.0, 0.0, near, 40, {first->state});
  ASSERT_FALSE(at_start.has_value());
  EXPECT_NE(at_start.error().reason.find("reaches a known point"), std::string::npos)
      << at_start.error().reason;
  const auto none = qs::solve_min_length_sqp(c, 1.0, 0.0, first->state, 40, {first->state});
  EXPECT_FALSE(none.has_value());
  // A known point far away and shorter than anything here: the run is not winning.
  const auto losing = second(scaled(0.5));
  ASSERT_FALSE(losing.has_value());
  EXPECT_NE(losing.error().reason.find("no shorter than a known point"), std::string::npos)
      << losing.error().reason;
  // Far away and longer: nothing changes.
  const auto alone = second(scaled(1.5));
  ASSERT_TRUE(alone.has_value()) << alone.error().reason;
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_NEAR(alone->state.impulses[i].time_s, first->state.impulses[i].time_s, 1e-9);
}

TEST(Sqp, AgreesWithKktNewtonAndSlsqpOnSeededLimitedRequests) {
  // Limited negative shapers (the report's high-mode protection): SQP from the unlimited
  // shaper. Its point must meet every constraint; KKT Newton on the active set it reports
  // (solve_active_set) must stay there with multipliers of the right sign (a KKT point of the
  // full problem); and SLSQP from the same start, a different local method, mostly lands on
  // the same optimum.
  const unsigned seed = 20261222;
  quell_test::LimitedRequests requests(seed, false);
  int converged = 0, kkt = 0, same = 0, both = 0;
  constexpr int kCases = 60;
  for (int k = 0; k < kCases; ++k) {
    const quell_test::LimitedRequest q = requests.next();
    ASSERT_FALSE(q.limits.empty());
    const auto kd = q.kind;
    const double p = q.peak, z = q.zeta, r = q.limits[0].frequency_hz;
    const qs::NegativeSolution* free = &q.free;
    qs::ConstrainedProblem c;
    c.equalities.impulses = free->sequence.size();
    c.equalities.at_model =
        kd == qs::NegativeKind::kEi ? qs::ModelCondition::kHump : qs::ModelCondition::kZero;
    c.equalities.model_derivatives = kd == qs::NegativeKind::kZvd ? 1 : 0;
    c.equalities.free_zeros = kd == qs::NegativeKind::kEi ? 2 : 0;
    c.limits = {{r, 0.0, q.limits[0].level}};
    c.peak = p;
    c.zeros_around_mode = kd == qs::NegativeKind::kEi;
    qs::SquareState start;
    start.impulses = free->sequence.impulses();
    start.zero_ratios = free->zero_ratios;
    const std::string where = "seed " + std::to_string(seed) + " case " + std::to_string(k);
    const auto a = qs::solve_min_length_sqp(c, 1.0, z, start);
    if (!a) continue;
    ++converged;
    EXPECT_LE(a->max_violation, 1e-10) << where;
    const qs::ImpulseSequence seq(a->state.impulses);
    EXPECT_LE(qs::residual_vibration(seq, r, 0.0), c.limits[0].level * (1 + 1e-9)) << where;
    double sum = 0.0;
    for (std::size_t i = 0; i + 1 < seq.size(); ++i) {
      sum += seq[i].amplitude;
      EXPECT_LE(std::abs(sum), p * (1 + 1e-9)) << where << " partial sum " << i;
    }
    if (kd == qs::NegativeKind::kEi) {
      EXPECT_LT(a->state.zero_ratios[0], 1.0) << where;
      EXPECT_GT(a->state.zero_ratios[1], 1.0) << where;
    }
    // KKT Newton on the reported active set, from SQP's point.
    qs::ActiveSetProblem ap;
    ap.equalities = c.equalities;
    for (const std::size_t i : a->active_limits) ap.at_level.push_back(c.limits[i]);
    ap.partial_sums = a->active_sums;
    const auto n = qs::solve_active_set(ap, 1.0, z, a->state);
    if (n) {
      const std::size_t ke = qs::equation_count(c.equalities);
      bool signs = true;
      for (std::size_t j = ke; j < n->multipliers.size(); ++j)
        signs = signs && n->multipliers[j] >= -1e-9;
      if (signs && std::abs(n->objective - a->objective) <= 1e-9 * a->objective) ++kkt;
    }
    const auto b = qs::solve_constrained(c, 1.0, z, start);
    if (!b) continue;
    ++both;
    if (std::abs(b->objective - a->objective) <= 1e-6 * b->objective) ++same;
  }
  // When written: SQP converged in 51 of 60 (the rest stall or find a subproblem
  // inconsistent: the limited fast path then tries its second start), KKT Newton confirmed all
  // 51, and SLSQP from the same start reached the same optimum in all 51. Fewer is a
  // regression.
  EXPECT_GE(converged, 50) << "seed " << seed;
  EXPECT_GE(kkt, converged - 1) << "seed " << seed;
  EXPECT_GE(same, both - 2) << "seed " << seed << ": agreed in " << same << " of " << both;
}

TEST(Sqp, RejectsMalformedProblems) {
  const qs::ConstrainedProblem c = negative_problem(3, 0, 1.0);
  const qs::SquareState s = perturbed(qs::negative_zv_undamped(1.0, 1.0), 1.1, 0.9);
  EXPECT_THROW((void)qs::solve_min_length_sqp(c, 1.0, 0.0, s, 0), std::invalid_argument);
  EXPECT_THROW((void)qs::solve_min_length_sqp(c, 1.0, 0.0, s, 1001), std::invalid_argument);
  EXPECT_THROW((void)qs::solve_min_length_sqp(c, -1.0, 0.0, s), std::invalid_argument);
  qs::ConstrainedProblem ls = c;
  ls.objective = qs::Objective::kLeastSquares;
  ls.samples = {{1.0, 0.0, 1.0}};
  EXPECT_THROW((void)qs::solve_min_length_sqp(ls, 1.0, 0.0, s), std::invalid_argument);
  // As many equalities as unknowns: ZVD's five on three impulses' five unknowns.
  EXPECT_THROW((void)qs::solve_min_length_sqp(negative_problem(3, 1, 1.0), 1.0, 0.0, s),
               std::invalid_argument);
  qs::ConstrainedProblem around = c;
  around.zeros_around_mode = true;  // no free zeros to hold around the mode
  EXPECT_THROW((void)qs::solve_min_length_sqp(around, 1.0, 0.0, s), std::invalid_argument);
  EXPECT_THROW((void)qs::solve_constrained(around, 1.0, 0.0, s), std::invalid_argument);
}
