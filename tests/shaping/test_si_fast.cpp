// The SI fast path (active-set KKT Newton, constrained.hpp / band.hpp) against SLSQP on the
// same requests, an independent closed form, and the bench grid it must cover.

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "quell/core/units.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/band.hpp"
#include "quell/shaping/closed_form.hpp"
#include "quell/shaping/constrained.hpp"
#include "quell/shaping/design.hpp"

namespace qs = quell::shaping;

namespace {

// What every SI shaper promises, re-checked here: unity gain, positive amplitudes, ordered
// times, V <= vtol on the whole band (scan + refined maxima).
void expect_valid_si(const qs::BandShaper& s, double f, double zeta, double vtol, double I,
                     const std::string& where) {
  EXPECT_NEAR(s.sequence.gain(), 1.0, 1e-12) << where;
  for (std::size_t i = 0; i < s.sequence.size(); ++i) {
    EXPECT_GT(s.sequence[i].amplitude, 0.0) << where;
    if (i > 0) {
      EXPECT_GT(s.sequence[i].time_s, s.sequence[i - 1].time_s) << where;
    }
  }
  const qs::BandPeak peak = qs::band_peak(s.sequence, zeta, (1 - I / 2) * f, (1 + I / 2) * f);
  EXPECT_LE(peak.residual, vtol + 1e-9) << where;
}

}  // namespace

TEST(BandBound, ProvesWhatDenseSamplingShowsAndRefusesWhatItDoesNot) {
  // Seeded random positive and mixed-sign sequences: the largest residual on the band from
  // 20001 samples (independent of the proof: residual_vibration) must be provable 1e-6 above
  // it and refused 1e-6 below it.
  const unsigned seed = 4242;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> amp(-0.3, 1.0), gap(0.05, 0.6), zeta(0.0, 0.15),
      lo(0.5, 1.5), width(0.05, 1.2);
  for (int k = 0; k < 40; ++k) {
    std::vector<qs::Impulse> imp;
    double t = 0.0;
    const int n = 2 + k % 5;
    for (int i = 0; i < n; ++i) {
      imp.push_back({t, amp(rng)});
      t += gap(rng);
    }
    const qs::ImpulseSequence seq(imp);
    if (std::abs(seq.gain()) < 0.2) continue;
    const double z = zeta(rng), f_lo = lo(rng), f_hi = f_lo + width(rng);
    double peak = 0.0;
    for (int j = 0; j <= 20000; ++j)
      peak = std::max(peak, qs::residual_vibration(seq, f_lo + (f_hi - f_lo) * j / 20000.0, z));
    const std::string where = "seed " + std::to_string(seed) + " case " + std::to_string(k);
    const qs::BandBound above = qs::band_bound(seq, z, f_lo, f_hi, peak * (1 + 1e-6));
    EXPECT_TRUE(above.holds) << where << " evaluations " << above.evaluations;
    EXPECT_LE(above.bound, peak * (1 + 1e-6)) << where;
    EXPECT_LE(above.peak, peak * (1 + 1e-9)) << where;  // a value of the curve
    EXPECT_FALSE(qs::band_bound(seq, z, f_lo, f_hi, peak * (1 - 1e-6)).holds) << where;
  }
  EXPECT_THROW((void)qs::band_bound(qs::ImpulseSequence({{0.0, 1.0}}), 0.0, 2.0, 1.0, 0.05),
               std::invalid_argument);
}

TEST(BandBound, MonotoneEndsAtTheBandEdges) {
  // Undamped ZV on the band whose edges sit at the level (V = |cos(pi r / 2)| = 0.05): the
  // proof to 1e-11 above the level. The curve rises monotonically to both edges; evaluated
  // there, they end the proof in 9 evaluations, where halving alone took 43.
  const double low = 2.0 / std::acos(-1.0) * std::acos(0.05);
  const qs::BandBound b = qs::band_bound(qs::zv(1.0, 0.0), 0.0, low, 2.0 - low, 0.05 + 1e-11);
  EXPECT_TRUE(b.holds);
  EXPECT_NEAR(b.peak, 0.05, 1e-12);  // the edges' value
  EXPECT_LE(b.evaluations, 10U);
  // Just below the edges' value the proof is refused (an edge evaluated exceeds it).
  EXPECT_FALSE(qs::band_bound(qs::zv(1.0, 0.0), 0.0, low, 2.0 - low, 0.05 - 1e-9).holds);
}

TEST(ActiveSet, TwoImpulseLowEdgeMatchesClosedForm) {
  // Two free impulses, unity gain and V = vtol at one frequency ratio lo, minimum length:
  // the optimum is A = [1/2, 1/2] (V(r) = |cos(pi r f t_2)|), so t_2 = acos(vtol) / (pi lo f).
  // Independent of the solver: a closed form.
  for (const double lo : {0.9, 0.975, 1.1}) {
    for (const double vtol : {0.03, 0.05, 0.1}) {
      qs::ActiveSetProblem p;
      p.equalities.impulses = 2;
      p.equalities.at_model = qs::ModelCondition::kNone;
      p.at_level.push_back({lo, 0.0, vtol});
      // Start before the first zero of V at lo (t_2 < 1 / (2 lo f)): the branch of the optimum.
      qs::SquareState start;
      start.impulses = {{0.0, 0.55}, {0.35 / (lo * 2.0), 0.45}};
      const auto r = qs::solve_min_length_active(p, 2.0, 0.0, start);
      ASSERT_TRUE(r.has_value()) << r.error().reason;
      const double t2 = std::acos(vtol) / (quell::kPi * lo * 2.0);
      EXPECT_NEAR(r->state.impulses[1].time_s, t2, 1e-12) << lo << " " << vtol;
      EXPECT_NEAR(r->state.impulses[0].amplitude, 0.5, 1e-12);
      EXPECT_NEAR(r->objective, quell::rad_per_s(2.0) * t2, 1e-11);
      // The limit pulls (the band edge would like to rise above vtol): mu > 0.
      ASSERT_EQ(r->multipliers.size(), 2u);
      EXPECT_GT(r->multipliers[1], 0.0);
      EXPECT_LE(r->max_equation_error, 1e-12);
      // Started beyond that zero, next to the other KKT point (V(lo) = vtol on the rising side,
      // t_2 = (pi - acos(vtol)) / (pi lo f), whose multiplier has the wrong sign), the descent
      // on the manifold still ends at the minimum (Newton on the KKT conditions alone stopped
      // at that other point).
      start.impulses[1].time_s = 0.65 / (lo * 2.0);
      const auto w = qs::solve_min_length_active(p, 2.0, 0.0, start);
      ASSERT_TRUE(w.has_value()) << w.error().reason;
      EXPECT_NEAR(w->state.impulses[1].time_s, t2, 1e-12) << lo << " " << vtol;
      EXPECT_GT(w->multipliers[1], 0.0);
    }
  }
}

TEST(ActiveSet, RejectsMalformedProblems) {
  qs::SquareState start;
  start.impulses = {{0.0, 0.5}, {0.5, 0.5}};
  qs::ActiveSetProblem p;
  p.equalities.impulses = 2;
  p.equalities.at_model = qs::ModelCondition::kNone;
  p.at_level = {{0.9, 0.0, 0.05}, {1.1, 0.0, 0.05}};  // 3 rows for 3 unknowns
  EXPECT_THAT([&] { (void)qs::solve_min_length_active(p, 1.0, 0.0, start); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("3 rows for 3 unknowns")));
  p.at_level = {{0.9, 0.0, -0.05}};
  EXPECT_THAT(
      [&] { (void)qs::solve_min_length_active(p, 1.0, 0.0, start); },
      ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("at_level.level")));
  p.at_level = {{0.9, 0.0, 0.05}};
  p.partial_sums = {{1, 1.0, 1.0}};
  EXPECT_THAT([&] { (void)qs::solve_min_length_active(p, 1.0, 0.0, start); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("partial_sums.last = 1 must be < 1")));
  p.partial_sums.clear();
  EXPECT_THAT(
      [&] { (void)qs::solve_min_length_active(p, -1.0, 0.0, start); },
      ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("frequency_hz")));
  p.watch = {{1.1, 0.0, 0.0}};
  EXPECT_THAT([&] { (void)qs::solve_min_length_active(p, 1.0, 0.0, start); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("watch.level")));
  p.watch.clear();
  p.restore_steps = -1;
  EXPECT_THAT(
      [&] { (void)qs::solve_min_length_active(p, 1.0, 0.0, start); },
      ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("restore_steps")));
  // Through solve_active_set too (3 rows for 5 unknowns: the minimum-length solver).
  p.equalities.impulses = 3;
  p.equalities.at_model = qs::ModelCondition::kZero;
  p.at_level.clear();
  qs::SquareState three;
  three.impulses = {{0.0, 0.25}, {0.5, 0.5}, {1.0, 0.25}};
  EXPECT_THROW((void)qs::solve_active_set(p, 1.0, 0.0, three), std::invalid_argument);
}

TEST(ActiveSet, WatchedLimitBlocksTheDescent) {
  // Three impulses, unity gain and V = vtol at the low edge of [0.85, 1.15] held as rows, the
  // high edge watched. From three equal impulses 0.3 s apart (the high edge within vtol) the
  // descent to a shorter shaper takes the high edge above vtol: the solver returns the first
  // point where it is, on the rows, with blocked = 0 (the caller then holds that edge too).
  const double vtol = 0.05;
  qs::SquareState start;
  start.impulses = {{0.0, 1.0 / 3}, {0.3, 1.0 / 3}, {0.6, 1.0 / 3}};
  qs::ActiveSetProblem p;
  p.equalities.impulses = 3;
  p.equalities.at_model = qs::ModelCondition::kNone;
  p.at_level = {{0.85, 0.0, vtol}};
  p.watch = {{1.15, 0.0, vtol}};
  const qs::ImpulseSequence s0(start.impulses);
  ASSERT_LE(qs::residual_vibration(s0, 1.15, 0.0), vtol);
  const auto r = qs::solve_min_length_active(p, 1.0, 0.0, start);
  ASSERT_TRUE(r.has_value()) << r.error().reason;
  EXPECT_EQ(r->blocked, 0);
  EXPECT_LE(r->max_equation_error, 1e-12);
  const qs::ImpulseSequence s(r->state.impulses);
  EXPECT_NEAR(qs::residual_vibration(s, 0.85, 0.0), vtol, 1e-12);
  EXPECT_GT(qs::residual_vibration(s, 1.15, 0.0), vtol);
  EXPECT_LT(s.duration_s(), s0.duration_s());
  // Without the watch it runs on to a KKT point of the low-edge rows alone, one that breaks
  // the high-edge limit: what the caller would only find out afterwards.
  p.watch.clear();
  const auto free = qs::solve_min_length_active(p, 1.0, 0.0, start);
  ASSERT_TRUE(free.has_value()) << free.error().reason;
  EXPECT_EQ(free->blocked, -1);
  EXPECT_GT(qs::residual_vibration(qs::ImpulseSequence(free->state.impulses), 1.15, 0.0), vtol);
  // A watched limit above its level at the start is not watched: [0.95, 1.05] from three
  // impulses a third of a second apart (V = 0.0585 at 1.05) runs to the end.
  start.impulses = {{0.0, 1.0 / 3}, {1.0 / 3, 1.0 / 3}, {2.0 / 3, 1.0 / 3}};
  p.at_level = {{0.95, 0.0, vtol}};
  p.watch = {{1.05, 0.0, vtol}};
  ASSERT_GT(qs::residual_vibration(qs::ImpulseSequence(start.impulses), 1.05, 0.0), vtol);
  const auto late = qs::solve_min_length_active(p, 1.0, 0.0, start);
  ASSERT_TRUE(late.has_value()) << late.error().reason;
  EXPECT_EQ(late->blocked, -1);
}

TEST(ActiveSet, OffRowsStartAnswersAtOnceWhenAsked) {
  // The SI fast path's first row set at I = 0.2, zeta = 0, V = 0.03: the 1-hump EI stretched
  // so that its band starts at 0.9 (both edges within 10 % of V), its hump (near 1.065) and
  // both edges held. The restore cannot bring that start onto those rows; with
  // newton_off_rows = false the solver says so at once instead of running KKT Newton, and the
  // next set (the low edge alone, the high one watched) converges from the same start to the
  // SI shaper solve_si returns.
  const double vtol = 0.03, lo = 0.9, hi = 1.1;
  const qs::ImpulseSequence ei = qs::ei_undamped(1.0, vtol);
  const auto band = qs::insensitivity(ei, 1.0, 0.0, vtol);
  ASSERT_TRUE(band.has_value());
  const double s = band->low / lo;
  ASSERT_GE(band->high / s, hi);
  qs::SquareState start;
  for (const qs::Impulse& i : ei.impulses()) start.impulses.push_back({i.time_s * s, i.amplitude});
  ASSERT_GE(qs::residual_vibration(qs::ImpulseSequence(start.impulses), hi, 0.0), 0.9 * vtol);
  start.hump_ratios = {1.065};
  qs::ActiveSetProblem p;
  p.equalities.impulses = 3;
  p.equalities.at_model = qs::ModelCondition::kNone;
  p.equalities.vtol = vtol;
  p.equalities.free_humps = 1;
  p.at_level = {{lo, 0.0, vtol}, {hi, 0.0, vtol}};
  p.newton_off_rows = false;
  const auto stalled = qs::solve_min_length_active(p, 1.0, 0.0, start);
  ASSERT_FALSE(stalled.has_value());
  EXPECT_THAT(stalled.error().reason, ::testing::HasSubstr("newton_off_rows = false"));
  p.at_level = {{lo, 0.0, vtol}};
  p.watch = {{hi, 0.0, vtol}};
  const auto low = qs::solve_min_length_active(p, 1.0, 0.0, start);
  ASSERT_TRUE(low.has_value()) << low.error().reason;
  EXPECT_EQ(low->blocked, -1);
  EXPECT_LE(low->jacobian_evaluations, 10);
  const auto si = qs::solve_si(1.0, 0.0, vtol, 0.2);
  ASSERT_TRUE(si.has_value()) << si.error().reason;
  EXPECT_TRUE(si->active_set);
  EXPECT_NEAR(qs::ImpulseSequence(low->state.impulses).duration_s(), si->sequence.duration_s(),
              1e-12);
}

namespace {

// The SI at 1 Hz for (I, zeta, vtol): answered by the fast path, valid, at SLSQP's length
// (1e-9) with SLSQP's impulse count (same_count), the answer left in *out when given.
void expect_fast_at_slsqp_length(double I, double z, double v, qs::BandShaper* out = nullptr,
                                 bool same_count = true) {
  const std::string where =
      "I " + std::to_string(I) + " zeta " + std::to_string(z) + " vtol " + std::to_string(v);
  const auto a = qs::solve_si(1.0, z, v, I);
  const auto b = qs::solve_si(1.0, z, v, I, qs::BandSolver::kSlsqp);
  ASSERT_TRUE(a.has_value()) << where << ": " << a.error().reason;
  ASSERT_TRUE(b.has_value()) << where << ": " << b.error().reason;
  EXPECT_TRUE(a->active_set) << where;
  expect_valid_si(*a, 1.0, z, v, I, where);
  EXPECT_NEAR(a->objective, b->objective, 1e-9 * b->objective) << where;
  if (same_count) {
    EXPECT_EQ(a->sequence.impulses().size(), b->sequence.impulses().size()) << where;
  }
  if (out != nullptr) *out = *a;
}

}  // namespace

TEST(SiFast, InteriorWatchJoinsTheMissingHump) {
  // Off-grid designs whose first sets lack a hump: the descent lifted the curve above vtol
  // inside the band, ran on, and the fast path ended in SLSQP. The band's quarter points are
  // now watched too; where the curve rises above vtol the hump joins, and the fast path gives
  // SLSQP's length.
  for (const auto& [I, z, v] :
       {std::tuple{0.49, 0.07, 0.02}, std::tuple{0.70, 0.12, 0.05}, std::tuple{0.70, 0.12, 0.02}})
    expect_fast_at_slsqp_length(I, z, v);
}

TEST(SiFast, JoinedHumpSendsTheNearerEdgeAway) {
  // Damped bands whose optimum holds a hump and one edge at vtol, the other edge below it: the
  // first set (both edges) leaves a hump above vtol, the hump joins, and no n-impulse shaper
  // holds all three. The edge nearer the hump now leaves, and the fast path gives SLSQP's
  // length (these went to SLSQP before).
  for (const auto& [I, z, v] : {std::tuple{0.35, 0.12, 0.04}, std::tuple{0.28, 0.12, 0.05},
                                std::tuple{0.35, 0.20, 0.05}, std::tuple{0.5, 0.0, 0.03}})
    expect_fast_at_slsqp_length(I, z, v);
}

TEST(SiFast, VanishingImpulseLeavesTheSet) {
  // The count rule (undamped bands) asks for one impulse more than these damped bands need:
  // the solve drives one impulse to vanish (amplitude to 0 or onto its neighbour), which
  // positivity refused and the design went to SLSQP, or which stayed in the answer as an
  // impulse of amplitude 2.6e-8 (I 0.63). The impulse now leaves and the set is solved
  // with one fewer.
  expect_fast_at_slsqp_length(0.07, 0.07, 0.05);  // two impulses
  expect_fast_at_slsqp_length(0.28, 0.07, 0.02);  // three
  expect_fast_at_slsqp_length(0.70, 0.03, 0.04);  // four: an amplitude went negative
  const auto s = qs::solve_si(1.0, 0.12, 0.10, 0.63);
  ASSERT_TRUE(s.has_value()) << s.error().reason;
  EXPECT_TRUE(s->active_set);
  const auto& im = s->sequence.impulses();
  EXPECT_EQ(im.size(), 3U);
  for (std::size_t i = 0; i < im.size(); ++i) {
    EXPECT_GT(im[i].amplitude, 1e-3) << "impulse " << i;
    if (i > 0) {
      EXPECT_GT(im[i].time_s - im[i - 1].time_s, 1e-3 * s->objective) << "impulse " << i;
    }
  }
}

TEST(SiFast, OneImpulseFewerThanTheCountRule) {
  // Wide or damped bands whose optimum has one impulse fewer than the count rule (the widest
  // undamped multi-hump EI) gives: from the rule's count no set settled and these went to
  // SLSQP, whose answers carry a zero or doubled impulse. The fast path now also tries one
  // impulse fewer; its answer is SLSQP's length with the impulses SLSQP's really are.
  for (const auto& [I, z, v, count] :
       {std::tuple{0.8, 0.1, 0.05, std::size_t{4}}, std::tuple{0.77, 0.12, 0.04, std::size_t{4}},
        std::tuple{0.98, 0.03, 0.05, std::size_t{5}}}) {
    qs::BandShaper a;
    expect_fast_at_slsqp_length(I, z, v, &a, false);
    EXPECT_EQ(a.sequence.impulses().size(), count) << "I " << I;
    EXPECT_LT(a.sequence.impulses().size(),
              static_cast<std::size_t>(qs::si_first_impulses(I, z, v)))
        << "I " << I;
  }
}

TEST(SiFast, AgreesWithSlsqpOnSeededRequests) {
  const unsigned seed = 20261214;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> freq(0.3, 30.0), width(0.04, 0.8), zeta(0.0, 0.12),
      level(0.03, 0.08);
  int fast = 0;
  constexpr int kCases = 24;
  for (int k = 0; k < kCases; ++k) {
    const double f = freq(rng), I = width(rng), z = zeta(rng), v = level(rng);
    const std::string where = "seed " + std::to_string(seed) + " case " + std::to_string(k) +
                              ": f " + std::to_string(f) + " I " + std::to_string(I) + " zeta " +
                              std::to_string(z) + " vtol " + std::to_string(v);
    const auto a = qs::solve_si(f, z, v, I, qs::BandSolver::kFast);
    const auto b = qs::solve_si(f, z, v, I, qs::BandSolver::kSlsqp);
    ASSERT_TRUE(a.has_value()) << where << ": " << a.error().reason;
    ASSERT_TRUE(b.has_value()) << where << ": " << b.error().reason;
    EXPECT_FALSE(b->active_set) << where;
    expect_valid_si(*a, f, z, v, I, where);
    expect_valid_si(*b, f, z, v, I, where);
    EXPECT_NEAR(a->objective, b->objective, 1e-6 * b->objective) << where;
    fast += a->active_set ? 1 : 0;
  }
  // The comparison above means something only if the fast path answered some of them.
  EXPECT_GE(fast, kCases / 3) << "seed " << seed << ": the fast path answered " << fast << " of "
                              << kCases;
}

TEST(SiFast, TakenOnTheBenchGrid) {
  // bench/bench_design.cpp's BM_Design_Si grid. The fast path answers all 30 (17 before the
  // narrow-band start and the other edge sets, 19 before the descent on the manifold, 25
  // before the restore's halving rule, 26 before a joined hump could send the nearer edge
  // away, 29 before one impulse fewer than the count rule's was tried; see docs/shapers.md);
  // fewer means a silent fallback.
  // Each answer is cross-checked against SLSQP.
  int fast = 0, cases = 0;
  std::string which;
  for (const double I : {0.05, 0.2, 0.3, 0.5, 0.8})
    for (const double z : {0.0, 0.05, 0.1})
      for (const double v : {0.03, 0.05}) {
        ++cases;
        const std::string where =
            "I " + std::to_string(I) + " zeta " + std::to_string(z) + " vtol " + std::to_string(v);
        const auto a = qs::solve_si(1.0, z, v, I);
        ASSERT_TRUE(a.has_value()) << where;
        expect_valid_si(*a, 1.0, z, v, I, where);
        if (!a->active_set) continue;
        ++fast;
        which += "\n  " + where;
        const auto b = qs::solve_si(1.0, z, v, I, qs::BandSolver::kSlsqp);
        ASSERT_TRUE(b.has_value()) << where;
        EXPECT_NEAR(a->objective, b->objective, 1e-6 * b->objective) << where;
      }
  EXPECT_GE(fast, 30) << "fast path on " << fast << " of " << cases << ":" << which;
}

TEST(SiFast, HumpRowsStayInsideTheBand) {
  // Off-grid designs where the solver had moved a hump row's ratio past the band edge
  // (1.1135 for a band ending at 1.105): a KKT point holding the curve at vtol outside the
  // band, verified and 1.8e-4 (2.7e-3) longer than the optimum. The hump now leaves and its
  // edge joins; the fast answer equals SLSQP's.
  for (const auto& [I, z, v] : {std::tuple{0.21, 0.07, 0.04}, std::tuple{0.35, 0.12, 0.10}}) {
    const std::string where =
        "I " + std::to_string(I) + " zeta " + std::to_string(z) + " vtol " + std::to_string(v);
    const auto a = qs::solve_si(1.0, z, v, I);
    const auto b = qs::solve_si(1.0, z, v, I, qs::BandSolver::kSlsqp);
    ASSERT_TRUE(a.has_value() && b.has_value()) << where;
    EXPECT_TRUE(a->active_set) << where;
    expect_valid_si(*a, 1.0, z, v, I, where);
    EXPECT_NEAR(a->objective, b->objective, 1e-9 * b->objective) << where;
  }
}

TEST(SiFast, DesignReportsTheSolver) {
  qs::ShaperSpec spec;
  spec.mode = {1.0, 0.0};
  spec.vtol = 0.05;
  spec.insensitivity = 0.3;  // a bench-grid case the fast path answers
  const auto s = qs::design(qs::Family::kSi, spec);
  ASSERT_TRUE(s.has_value()) << s.error().reason;
  EXPECT_EQ(s->method, qs::Method::kSolved);
  EXPECT_EQ(s->solver, "active-set");
  spec.mode = {1.0, 0.12};
  spec.insensitivity = 0.35;
  // One it does not: damped, V 0.008 (below the warm-start table's V range, and no cold start
  // settles). (V 0.02 here went to SLSQP until the table's continued nodes covered it.)
  spec.vtol = 0.008;
  const auto t = qs::design(qs::Family::kSi, spec);
  ASSERT_TRUE(t.has_value()) << t.error().reason;
  EXPECT_EQ(t->solver, "slsqp");
  // Other solver families leave it empty.
  qs::ShaperSpec ei_spec;
  ei_spec.mode = {1.0, 0.05};
  const auto ei = qs::design(qs::Family::kEi, ei_spec);
  ASSERT_TRUE(ei.has_value());
  EXPECT_TRUE(ei->solver.empty());
}
