// The FS and limited negative fast paths (the active-set solver on sample / limit / partial-sum
// rows, solve_active_set in constrained.hpp) against SLSQP on the same requests, a closed-form
// vertex, and the bench grids they must cover.

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "quell/core/units.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/band.hpp"
#include "quell/shaping/constrained.hpp"
#include "quell/shaping/design.hpp"
#include "quell/shaping/negative.hpp"
#include "quell_test/limited_requests.hpp"

namespace qs = quell::shaping;

namespace {

// What every FS shaper promises, re-checked here by residual_vibration at each sample: unity
// gain, positive amplitudes, ordered times, V <= vtol at the samples.
void expect_valid_fs(const qs::BandShaper& s, double lo_hz, double hi_hz, double zeta, double vtol,
                     std::size_t samples, const std::string& where) {
  EXPECT_NEAR(s.sequence.gain(), 1.0, 1e-12) << where;
  for (std::size_t i = 0; i < s.sequence.size(); ++i) {
    EXPECT_GT(s.sequence[i].amplitude, 0.0) << where;
    if (i > 0) {
      EXPECT_GT(s.sequence[i].time_s, s.sequence[i - 1].time_s) << where;
    }
  }
  for (std::size_t k = 0; k < samples; ++k) {
    const double f =
        lo_hz + (hi_hz - lo_hz) * static_cast<double>(k) / static_cast<double>(samples - 1);
    EXPECT_LE(qs::residual_vibration(s.sequence, f, zeta), vtol + 1e-9) << where << " sample " << k;
  }
}

// What every limited negative shaper promises: unity gain, ordered times from 0, partial sums
// in [-P, P], every limit met, and the family's conditions at the mode.
void expect_valid_limited(const qs::NegativeSolution& s, qs::NegativeKind kind, double f,
                          double zeta, double peak, double vtol,
                          const std::vector<qs::ModeLimit>& limits, const std::string& where) {
  const qs::ImpulseSequence& q = s.sequence;
  EXPECT_NEAR(q.gain(), 1.0, 1e-12) << where;
  EXPECT_EQ(q[0].time_s, 0.0) << where;
  double sum = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(q[i].time_s, q[i - 1].time_s) << where;
    }
    sum += q[i].amplitude;
    EXPECT_LE(std::abs(sum), peak * (1 + 1e-9)) << where << " partial sum " << i;
  }
  for (const qs::ModeLimit& l : limits)
    EXPECT_LE(qs::residual_vibration(q, l.frequency_hz, l.zeta), l.level + 1e-9) << where;
  const double v = qs::residual_vibration(q, f, zeta);
  if (kind == qs::NegativeKind::kEi) {
    EXPECT_NEAR(v, vtol, 1e-9) << where;
    EXPECT_NEAR(qs::residual_slope(q, f, zeta), 0.0, 1e-7) << where;
    for (const double r : s.zero_ratios)
      EXPECT_LE(qs::residual_vibration(q, r * f, zeta), 1e-9) << where;
    // An EI shaper's zeros on either side of the mode (not both moved to high modes).
    ASSERT_EQ(s.zero_ratios.size(), 2U) << where;
    EXPECT_LT(s.zero_ratios[0], 1.0) << where;
    EXPECT_GT(s.zero_ratios[1], 1.0) << where;
  } else {
    EXPECT_LE(v, 1e-9) << where;
    if (kind == qs::NegativeKind::kZvd) {
      EXPECT_LE(qs::vibration_derivative(q, f, zeta, 1), 1e-9) << where;
    }
  }
}

// The limited negative fast path answered (its SQP starts or the active-set loop after them),
// not the SLSQP fallback.
bool fast_path(const qs::NegativeSolution& s) {
  return s.solver == "sqp" || s.solver == "active-set";
}

}  // namespace

TEST(ActiveSetVertex, TwoImpulsesTwoSamplesMatchClosedForm) {
  // Two free impulses, unity gain and V = vtol at two ratios r1 < r2 (undamped): three rows for
  // three unknowns. V^2 = a^2 + b^2 + 2ab cos(r tau) (b = 1 - a) is equal at both ratios on the
  // first branch when r1 tau = 2 pi - r2 tau, tau = 2 pi / (r1 + r2); then 1 - 2ab (1 - c) =
  // vtol^2 with c = cos(r1 tau) gives ab, and a is the larger root. Independent of the solver.
  for (const double r1 : {0.95, 0.98}) {
    for (const double vtol : {0.1, 0.2}) {
      const double r2 = 2.0 - r1;
      qs::ActiveSetProblem p;
      p.equalities.impulses = 2;
      p.equalities.at_model = qs::ModelCondition::kNone;
      p.at_level = {{r1, 0.0, vtol}, {r2, 0.0, vtol}};
      const double tau = 2.0 * quell::kPi / (r1 + r2);
      const double c = std::cos(r1 * tau);
      const double ab = (1.0 - vtol * vtol) / (2.0 * (1.0 - c));
      const double a = 0.5 + std::sqrt(0.25 - ab);
      const double f = 1.5;  // Hz; t = tau / (2 pi f)
      qs::SquareState start;
      start.impulses = {{0.0, 0.6}, {0.9 * tau / (2.0 * quell::kPi * f), 0.4}};
      const auto r = qs::solve_active_set(p, f, 0.0, start);
      ASSERT_TRUE(r.has_value()) << r.error().reason;
      EXPECT_NEAR(r->state.impulses[1].time_s, tau / (2.0 * quell::kPi * f), 1e-12)
          << r1 << " " << vtol;
      EXPECT_NEAR(r->state.impulses[0].amplitude, a, 1e-10) << r1 << " " << vtol;
      EXPECT_NEAR(r->objective, tau, 1e-11);
      ASSERT_EQ(r->multipliers.size(), 3u);
      EXPECT_LE(r->max_equation_error, 1e-12);
      EXPECT_LE(r->max_stationarity, 1e-12);
      // Fewer rows go to solve_min_length_active: the one-edge closed form of test_si_fast.
      p.at_level = {{r1, 0.0, vtol}};
      start.impulses = {{0.0, 0.55}, {0.35 / (r1 * f), 0.45}};
      const auto one = qs::solve_active_set(p, f, 0.0, start);
      ASSERT_TRUE(one.has_value()) << one.error().reason;
      EXPECT_NEAR(one->state.impulses[1].time_s, std::acos(vtol) / (quell::kPi * r1 * f), 1e-12);
    }
  }
}

TEST(ActiveSetVertex, RejectsMoreRowsThanUnknowns) {
  qs::ActiveSetProblem p;
  p.equalities.impulses = 2;
  p.equalities.at_model = qs::ModelCondition::kNone;
  p.at_level = {{0.9, 0.0, 0.05}, {1.0, 0.0, 0.05}, {1.1, 0.0, 0.05}};
  qs::SquareState start;
  start.impulses = {{0.0, 0.5}, {0.5, 0.5}};
  EXPECT_THAT([&] { (void)qs::solve_active_set(p, 1.0, 0.0, start); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("shaping::solve_active_set: the active set has 4 rows "
                                       "for 3 unknowns")));
  p.at_level = {{0.9, 0.0, 0.05}};
  p.partial_sums = {{0, 2.0, 1.0}};
  EXPECT_THAT([&] { (void)qs::solve_active_set(p, 1.0, 0.0, start); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("partial_sums.sign = 2 must be +1 or -1")));
}

TEST(FsFast, AgreesWithSlsqpOnSeededRequests) {
  const unsigned seed = 20261215;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> freq(0.3, 30.0), width(0.05, 0.7), zeta(0.0, 0.12),
      level(0.03, 0.1);
  std::uniform_int_distribution<int> count(3, 15);
  int fast = 0;
  constexpr int kCases = 20;
  for (int k = 0; k < kCases; ++k) {
    const double f = freq(rng), w = width(rng), z = zeta(rng), v = level(rng);
    const auto n = static_cast<std::size_t>(count(rng));
    const double lo = f * (1 - w / 2), hi = f * (1 + w / 2);
    const std::string where = "seed " + std::to_string(seed) + " case " + std::to_string(k) +
                              ": band " + std::to_string(lo) + ".." + std::to_string(hi) +
                              " zeta " + std::to_string(z) + " vtol " + std::to_string(v) +
                              " samples " + std::to_string(n);
    const auto a = qs::solve_fs(lo, hi, z, v, n, qs::BandSolver::kFast);
    const auto b = qs::solve_fs(lo, hi, z, v, n, qs::BandSolver::kSlsqp);
    ASSERT_TRUE(a.has_value()) << where << ": " << a.error().reason;
    ASSERT_TRUE(b.has_value()) << where << ": " << b.error().reason;
    EXPECT_FALSE(b->active_set) << where;
    expect_valid_fs(*a, lo, hi, z, v, n, where);
    expect_valid_fs(*b, lo, hi, z, v, n, where);
    EXPECT_NEAR(a->objective, b->objective, 1e-6 * b->objective) << where;
    fast += a->active_set ? 1 : 0;
  }
  // The fast path answered 9 of the 20 when it was written (the rest go to SLSQP: KKT Newton
  // does not converge from the stretched starts, docs/shapers.md); fewer is a regression.
  EXPECT_GE(fast, 9) << "seed " << seed << ": the fast path answered " << fast << " of " << kCases;
}

TEST(FsFast, VanishingImpulseLeavesTheSet) {
  // Damped bands where the count rule asks for four impulses and the optimum has three: the
  // solve put two impulses at one time (refused as unordered: these went to SLSQP). The pair
  // now merges and the set is solved with one impulse fewer, at SLSQP's length.
  for (const auto& [w, z, n] :
       {std::tuple{0.40, 0.12, std::size_t{9}}, std::tuple{0.40, 0.12, std::size_t{5}},
        std::tuple{0.40, 0.05, std::size_t{15}}}) {
    const std::string where = "width " + std::to_string(w) + " zeta " + std::to_string(z) +
                              " samples " + std::to_string(n);
    const auto a = qs::solve_fs(1 - w / 2, 1 + w / 2, z, 0.05, n);
    const auto b = qs::solve_fs(1 - w / 2, 1 + w / 2, z, 0.05, n, qs::BandSolver::kSlsqp);
    ASSERT_TRUE(a.has_value()) << where << ": " << a.error().reason;
    ASSERT_TRUE(b.has_value()) << where << ": " << b.error().reason;
    EXPECT_TRUE(a->active_set) << where;
    expect_valid_fs(*a, 1 - w / 2, 1 + w / 2, z, 0.05, n, where);
    EXPECT_NEAR(a->objective, b->objective, 1e-9 * b->objective) << where;
    EXPECT_EQ(a->sequence.impulses().size(), b->sequence.impulses().size()) << where;
  }
}

TEST(FsFast, TakenOnTheBenchGrid) {
  // bench/bench_design.cpp's BM_Design_Fs grid: all 6 answered by the fast path since the
  // spread start (4 before: the width-0.1 bands went to SLSQP); fewer means a silent fallback.
  // Each answer is cross-checked against SLSQP: never longer, and equal where SLSQP finds the
  // same optimum (at width 0.1, zeta 0 it stops 0.05 % longer, at a point the fast path's
  // verified KKT point beats).
  int fast = 0, cases = 0;
  std::string missed;
  for (const double w : {0.1, 0.3, 0.6})
    for (const double z : {0.0, 0.1}) {
      ++cases;
      const std::string where = "width " + std::to_string(w) + " zeta " + std::to_string(z);
      const auto a = qs::solve_fs(1 - w / 2, 1 + w / 2, z, 0.05, 9);
      const auto b = qs::solve_fs(1 - w / 2, 1 + w / 2, z, 0.05, 9, qs::BandSolver::kSlsqp);
      ASSERT_TRUE(a.has_value()) << where;
      ASSERT_TRUE(b.has_value()) << where;
      expect_valid_fs(*a, 1 - w / 2, 1 + w / 2, z, 0.05, 9, where);
      EXPECT_LE(a->objective, b->objective * (1 + 1e-6)) << where;
      if (w != 0.1 || z != 0.0) {
        EXPECT_NEAR(a->objective, b->objective, 1e-6 * b->objective) << where;
      }
      if (a->active_set)
        ++fast;
      else
        missed += "\n  " + where;
    }
  EXPECT_GE(fast, 6) << "fast path on " << fast << " of " << cases << "; missed:" << missed;
}

TEST(NegativeLimitedFast, AgreesWithSlsqpOnSeededRequests) {
  const unsigned seed = 20261216;
  quell_test::LimitedRequests requests(seed, false);
  int fast = 0, bound = 0;
  constexpr int kCases = 18;
  for (int k = 0; k < kCases; ++k) {
    const quell_test::LimitedRequest q = requests.next();
    ASSERT_FALSE(q.limits.empty());
    const auto kd = q.kind;
    const double p = q.peak, z = q.zeta, f = 1.0;
    const std::vector<qs::ModeLimit>& limits = q.limits;
    const std::string where = "seed " + std::to_string(seed) + " case " + std::to_string(k) +
                              ": kind " + std::to_string(static_cast<int>(kd)) + " P " +
                              std::to_string(p) + " zeta " + std::to_string(z) + " limit at " +
                              std::to_string(limits[0].frequency_hz) + " Hz level " +
                              std::to_string(limits[0].level);
    const auto a = qs::solve_negative_limited(kd, f, z, p, 0.05, limits, qs::BandSolver::kFast);
    const auto b = qs::solve_negative_limited(kd, f, z, p, 0.05, limits, qs::BandSolver::kSlsqp);
    if (!b) continue;  // SLSQP finds none: nothing to compare (counted below)
    ++bound;
    ASSERT_TRUE(a.has_value()) << where << ": " << a.error().reason;
    EXPECT_EQ(b->solver, "slsqp") << where;
    expect_valid_limited(*a, kd, f, z, p, 0.05, limits, where);
    expect_valid_limited(*b, kd, f, z, p, 0.05, limits, where);
    // SLSQP from its starts finds the shortest it can; the fast path's KKT point is no longer.
    EXPECT_LE(a->sequence.duration_s(), b->sequence.duration_s() * (1 + 1e-6)) << where;
    if (fast_path(*a)) {
      ++fast;
      EXPECT_NEAR(a->sequence.duration_s(), b->sequence.duration_s(),
                  1e-6 * b->sequence.duration_s())
          << where;
    }
  }
  // 18 of the 18 requests had an SLSQP answer; the fast path answered 17 when it was written
  // (the active-set loop) and 18 with SQP first; fewer is a regression.
  EXPECT_GE(bound, 18) << "seed " << seed;
  EXPECT_GE(fast, 18) << "seed " << seed << ": the fast path answered " << fast << " of " << bound;
}

TEST(NegativeLimitedFast, OneOrTwoLimitsAgainstSlsqp) {
  // Wider than AgreesWithSlsqpOnSeededRequests: a quarter of the requests carry a second
  // limit. The fast path is a local method, and so is SLSQP from its starts: on this
  // non-convex problem each settles in some requests at a longer local optimum than the
  // other finds. Every answer is checked against its constraints; the counts are floors and
  // ceilings as measured when this was written (more longer answers, or fewer fast ones, is
  // a regression).
  const unsigned seed = 20261215;
  quell_test::LimitedRequests requests(seed, true);
  int fast = 0, bound = 0, longer = 0, shorter = 0;
  double worst = 0.0;
  std::string longer_at;
  constexpr int kCases = 60;
  for (int k = 0; k < kCases; ++k) {
    const quell_test::LimitedRequest q = requests.next();
    ASSERT_FALSE(q.limits.empty());
    const auto kd = q.kind;
    const double p = q.peak, z = q.zeta;
    const std::vector<qs::ModeLimit>& limits = q.limits;
    const std::string where = "seed " + std::to_string(seed) + " case " + std::to_string(k);
    const auto a = qs::solve_negative_limited(kd, 1.0, z, p, 0.05, limits, qs::BandSolver::kFast);
    const auto b = qs::solve_negative_limited(kd, 1.0, z, p, 0.05, limits, qs::BandSolver::kSlsqp);
    if (a) expect_valid_limited(*a, kd, 1.0, z, p, 0.05, limits, where);
    if (b) expect_valid_limited(*b, kd, 1.0, z, p, 0.05, limits, where);
    if (!b) continue;
    ++bound;
    ASSERT_TRUE(a.has_value()) << where
                               << ": SLSQP answers, the fast path (SLSQP its fallback) not";
    if (fast_path(*a)) ++fast;
    const double rel = a->sequence.duration_s() / b->sequence.duration_s() - 1.0;
    worst = std::max(worst, rel);
    if (rel > 1e-6) {
      ++longer;
      longer_at += ' ';
      longer_at += std::to_string(k);
      longer_at += " (+";
      longer_at += std::to_string(100 * rel);
      longer_at += " %)";
    }
    if (rel < -1e-6) ++shorter;
  }
  // When written (the active-set loop): SLSQP answered all 60, the fast path 50 of them; its
  // answer was longer in 4 (+0.07 % to +0.98 %), shorter in none. With SQP first (2026-12-22):
  // the fast path answered 59, longer in 1 (#7, +1.7 %), shorter in none.
  EXPECT_GE(bound, 60) << "seed " << seed;
  EXPECT_GE(fast, 59) << "seed " << seed << ": the fast path answered " << fast << " of " << bound;
  EXPECT_LE(longer, 1) << "longer than SLSQP at" << longer_at << "; shorter in " << shorter;
  EXPECT_LE(worst, 0.02) << "longer than SLSQP at" << longer_at;
}

TEST(NegativeLimitedFast, TakenOnTheBenchGrid) {
  // bench/bench_design.cpp's BM_Design_NegEi_Limited grid (negative EI, P = 1, V = 0.05, a 50%
  // limit at 5, 7 or 9 Hz): every design answered by the fast path when it was written.
  int fast = 0, cases = 0;
  std::string missed;
  for (const double f_hi : {5.0, 7.0, 9.0})
    for (const double z : {0.0, 0.05}) {
      ++cases;
      const std::string where = "limit " + std::to_string(f_hi) + " Hz zeta " + std::to_string(z);
      const std::vector<qs::ModeLimit> lim{{f_hi, 0.0, 0.5}};
      const auto a = qs::solve_negative_limited(qs::NegativeKind::kEi, 1.0, z, 1.0, 0.05, lim);
      const auto b = qs::solve_negative_limited(qs::NegativeKind::kEi, 1.0, z, 1.0, 0.05, lim,
                                                qs::BandSolver::kSlsqp);
      ASSERT_TRUE(a.has_value()) << where;
      ASSERT_TRUE(b.has_value()) << where;
      expect_valid_limited(*a, qs::NegativeKind::kEi, 1.0, z, 1.0, 0.05, lim, where);
      EXPECT_NEAR(a->sequence.duration_s(), b->sequence.duration_s(),
                  1e-6 * b->sequence.duration_s())
          << where;
      if (a->solver == "sqp")
        ++fast;
      else
        missed += "\n  " + where;
    }
  EXPECT_GE(fast, 6) << "fast path on " << fast << " of " << cases << "; missed:" << missed;
}

TEST(NegativeLimitedFast, FindsShapersWithNoPartialSumAtThePeak) {
  // Two negative ZV requests from random cross-checks (seeds 5 and 9 of a 150-request scan,
  // a limit at a share of what the unlimited shaper leaves at a high mode). Their shortest
  // shapers hold no partial sum at +-P; before the active-set loop tried that set it answered
  // the first 52 % longer than SLSQP, and the second (where SLSQP finds none) not at all. SQP
  // (the fast path now) lets the partial sums leave and join as its subproblems choose.
  struct Request {
    double peak, zeta, limit_hz, level;
  };
  for (const Request& r :
       {Request{2.3770803281771986, 0.016133879457164057, 6.7230527524738175, 3.2795263983400731},
        Request{1.5355359517862039, 0.080073863711290327, 9.5303484912520311, 1.604704707282478}}) {
    const std::string where =
        "P " + std::to_string(r.peak) + " limit at " + std::to_string(r.limit_hz) + " Hz";
    const std::vector<qs::ModeLimit> lim{{r.limit_hz, 0.0, r.level}};
    const auto a =
        qs::solve_negative_limited(qs::NegativeKind::kZv, 1.0, r.zeta, r.peak, 0.05, lim);
    ASSERT_TRUE(a.has_value()) << where << ": " << a.error().reason;
    EXPECT_TRUE(fast_path(*a)) << where << ": " << a->solver;
    expect_valid_limited(*a, qs::NegativeKind::kZv, 1.0, r.zeta, r.peak, 0.05, lim, where);
    double sum = 0.0;
    for (std::size_t i = 0; i + 1 < a->sequence.size(); ++i) {
      sum += a->sequence[i].amplitude;
      EXPECT_LT(std::abs(sum), r.peak * (1 - 1e-3)) << where << " partial sum " << i;
    }
    const auto b = qs::solve_negative_limited(qs::NegativeKind::kZv, 1.0, r.zeta, r.peak, 0.05, lim,
                                              qs::BandSolver::kSlsqp);
    if (b) {
      EXPECT_LE(a->sequence.duration_s(), b->sequence.duration_s() * (1 + 1e-6)) << where;
    }
  }
}

TEST(NegativeLimitedFast, EiZerosStayAroundTheMode) {
  // A random negative EI request (seed 2 #182 of the docs' 300-request scans). Without
  // ConstrainedProblem::zeros_around_mode SLSQP moved both free zeros to 6 and 12 times the
  // mode: the equations held (5 % at the mode, zero slope there) at half the length, but V was
  // 17 % at +-10 % -- no EI shaper -- and --solver thorough returned it. Every solver now keeps
  // one zero below the mode and one above, and the band between them within V.
  const double peak = 1.4532136807955909, zeta = 0.076307926495434927;
  const std::vector<qs::ModeLimit> lim{{7.6391544136150253, 0.0, 3.0676745869076756}};
  for (const qs::BandSolver s :
       {qs::BandSolver::kFast, qs::BandSolver::kSlsqp, qs::BandSolver::kThorough}) {
    const std::string where = qs::band_solver_name(s);
    const auto a = qs::solve_negative_limited(qs::NegativeKind::kEi, 1.0, zeta, peak, 0.05, lim, s);
    ASSERT_TRUE(a.has_value()) << where << ": " << a.error().reason;
    expect_valid_limited(*a, qs::NegativeKind::kEi, 1.0, zeta, peak, 0.05, lim, where);
    for (const double r : {0.9, 0.95, 1.05, 1.1})
      EXPECT_LT(qs::residual_vibration(a->sequence, r, zeta), 0.05) << where << " at " << r;
    EXPECT_GT(a->sequence.duration_s(), 0.6) << where;  // not the half-length impostor
  }
}

TEST(NegativeLimitedFast, ThoroughKeepsTheShorterOfBoth) {
  // A random negative EI request (seed 1 #26 of the docs' 300-request scans) where SQP's
  // starts settle in a local optimum 4.8 % longer than the one SLSQP, from one of its scaled
  // starts, finds (the worst such over 1200 requests): BandSolver::kThorough runs both and
  // keeps SLSQP's.
  const double peak = 1.1330729649226208, zeta = 0.026031510214238981;
  const std::vector<qs::ModeLimit> lim{{8.6332819584447797, 0.0, 2.2849591472631312}};
  const auto solve = [&](qs::BandSolver s) {
    return qs::solve_negative_limited(qs::NegativeKind::kEi, 1.0, zeta, peak, 0.05, lim, s);
  };
  const auto a = solve(qs::BandSolver::kFast), b = solve(qs::BandSolver::kSlsqp),
             c = solve(qs::BandSolver::kThorough);
  ASSERT_TRUE(a.has_value()) << a.error().reason;
  ASSERT_TRUE(b.has_value()) << b.error().reason;
  ASSERT_TRUE(c.has_value()) << c.error().reason;
  expect_valid_limited(*c, qs::NegativeKind::kEi, 1.0, zeta, peak, 0.05, lim, "thorough");
  EXPECT_NEAR(c->sequence.duration_s(),
              std::min(a->sequence.duration_s(), b->sequence.duration_s()), 1e-12);
  EXPECT_EQ(a->solver, "sqp");
  EXPECT_LT(c->sequence.duration_s(), 0.96 * a->sequence.duration_s());
  EXPECT_EQ(c->solver, "slsqp");
  // Where the fast path is the optimum, thorough returns its answer (a tie goes to it).
  const std::vector<qs::ModeLimit> seven{{7.0, 0.0, 0.5}};
  const auto d = qs::solve_negative_limited(qs::NegativeKind::kEi, 1.0, 0.0, 1.0, 0.05, seven,
                                            qs::BandSolver::kThorough);
  const auto e = qs::solve_negative_limited(qs::NegativeKind::kEi, 1.0, 0.0, 1.0, 0.05, seven);
  ASSERT_TRUE(d.has_value()) << d.error().reason;
  ASSERT_TRUE(e.has_value()) << e.error().reason;
  EXPECT_EQ(d->solver, "sqp");
  EXPECT_EQ(d->sequence.duration_s(), e->sequence.duration_s());
  // SI and FS take the choice too: never longer than either solver alone.
  const auto si_t = qs::solve_si(1.0, 0.1, 0.05, 0.5, qs::BandSolver::kThorough);
  const auto fs_t = qs::solve_fs(0.85, 1.15, 0.0, 0.05, 9, qs::BandSolver::kThorough);
  ASSERT_TRUE(si_t && fs_t);
  for (const qs::BandSolver s : {qs::BandSolver::kFast, qs::BandSolver::kSlsqp}) {
    const auto si = qs::solve_si(1.0, 0.1, 0.05, 0.5, s);
    const auto fs = qs::solve_fs(0.85, 1.15, 0.0, 0.05, 9, s);
    ASSERT_TRUE(si && fs);
    EXPECT_LE(si_t->objective, si->objective * (1 + 1e-12)) << qs::band_solver_name(s);
    EXPECT_LE(fs_t->objective, fs->objective * (1 + 1e-12)) << qs::band_solver_name(s);
  }
}

TEST(BandSolverNames, RoundTripAndBadNames) {
  for (const qs::BandSolver s :
       {qs::BandSolver::kFast, qs::BandSolver::kSlsqp, qs::BandSolver::kThorough})
    EXPECT_EQ(qs::parse_band_solver(qs::band_solver_name(s)), s);
  EXPECT_THAT([] { (void)qs::parse_band_solver("best"); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("solver = 'best' is not one of fast, slsqp, thorough")));
  qs::ShaperSpec spec;
  spec.mode = {1.0, 0.0};
  spec.solver = qs::BandSolver::kThorough;
  EXPECT_THAT([&] { (void)qs::design(qs::Family::kZvd, spec); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("solver = thorough applies to si")));
  EXPECT_THAT([&] { (void)qs::design(qs::Family::kNegEi, spec); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("negei without limits")));
  spec.limits = {{7.0, 0.0, 0.5}};
  const auto neg = qs::design(qs::Family::kNegEi, spec);
  ASSERT_TRUE(neg.has_value()) << neg.error().reason;
  EXPECT_EQ(neg->solver, "sqp");
}

TEST(FsFast, DesignReportsTheSolver) {
  qs::ShaperSpec spec;
  spec.mode = {1.0, 0.0};
  spec.band_low_hz = 0.85;
  spec.band_high_hz = 1.15;
  const auto fs = qs::design(qs::Family::kFs, spec);
  ASSERT_TRUE(fs.has_value()) << fs.error().reason;
  EXPECT_EQ(fs->solver, "active-set");
  qs::ShaperSpec neg;
  neg.mode = {1.0, 0.0};
  const auto free = qs::design(qs::Family::kNegEi, neg);
  ASSERT_TRUE(free.has_value());
  EXPECT_TRUE(free->solver.empty());  // the square solver's unlimited shaper
  neg.limits = {{7.0, 0.0, 0.5}};
  const auto lim = qs::design(qs::Family::kNegEi, neg);
  ASSERT_TRUE(lim.has_value()) << lim.error().reason;
  EXPECT_EQ(lim->solver, "sqp");
}
