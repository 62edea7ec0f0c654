// Digital shapers (report "Input Shapers for Digital Systems", Eqs. 13-20, FIGS. 38-45).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "quell/shaping/analysis.hpp"
#include "quell/shaping/design.hpp"
#include "quell/shaping/digital.hpp"

using namespace quell::shaping;

namespace {

ShaperSpec spec_for(const Mode& m) {
  ShaperSpec s;
  s.mode = m;
  return s;
}

DigitalShaper must(quell::Expected<DigitalShaper> d) {
  if (!d) {
    ADD_FAILURE() << "no solution: " << d.error().reason;
    return {};
  }
  return std::move(*d);
}

// Largest |V_a - V_b| over frequency ratios 0.5..1.5 of the mode: how far two sequences'
// sensitivity curves are apart.
double curve_distance(const ImpulseSequence& a, const ImpulseSequence& b, const Mode& m) {
  double worst = 0;
  for (int k = 0; k <= 400; ++k) {
    const double f = m.frequency_hz * (0.5 + k / 400.0);
    worst = std::max(worst,
                     std::abs(residual_vibration(a, f, m.zeta) - residual_vibration(b, f, m.zeta)));
  }
  return worst;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

}  // namespace

// ---- Report case of FIGS. 39-40: ZVD ("three-impulse sequence") at 2.88 Hz, zeta 0, 10 Hz. ----

TEST(DigitalReportCase, ExactFiveImpulseSequenceEqualsTheMatrixMethod) {
  const Mode m{2.88, 0.0};
  const DigitalShaper exact = must(design_digital(Family::kZvd, {m}, MultiMode::kConvolve,
                                                  spec_for(m), 0.1, DigitalMethod::kExact));
  const DigitalShaper matrix = must(design_digital(Family::kZvd, {m}, MultiMode::kConvolve,
                                                   spec_for(m), 0.1, DigitalMethod::kMatrix));
  // Report: the three-impulse sequence becomes five impulses at 0, dt floor(t/dt), +dt,
  // dt floor(2t/dt), +dt (Eq. 13): t = 0.1736 s, so steps 0, 1, 2, 3, 4 (0.4 s).
  ASSERT_EQ(exact.steps.size(), 5u);
  ASSERT_EQ(matrix.steps.size(), 5u);
  EXPECT_NEAR(exact.sequence.duration_s(), 0.4, 1e-15);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(exact.steps[k].step, static_cast<std::int64_t>(k));
    EXPECT_EQ(matrix.steps[k].step, static_cast<std::int64_t>(k));
    // Two independent solutions (NNLS minimum length vs LU on Eq. 16) agree: the report's
    // "the new method yields the same sequence as GAMS will".
    EXPECT_NEAR(exact.steps[k].amplitude, matrix.steps[k].amplitude, 1e-12);
    EXPECT_GT(exact.steps[k].amplitude, 0.0);
    // Undamped: the unique solution is symmetric in time.
    EXPECT_NEAR(exact.steps[k].amplitude, exact.steps[4 - k].amplitude, 1e-12);
  }
  // Our values (FIG. 40b is missing from the text): 0.163513, 0.154683, 0.363608.
  EXPECT_NEAR(exact.steps[0].amplitude, 0.163513, 5e-7);
  EXPECT_NEAR(exact.steps[1].amplitude, 0.154683, 5e-7);
  EXPECT_NEAR(exact.steps[2].amplitude, 0.363608, 5e-7);
  for (const ConstraintCheck& c : exact.checks) EXPECT_LE(c.residual, 1e-12) << c.name;
  EXPECT_NEAR(exact.report[0].cancelled_frequency_hz, 2.88, 1e-6);
}

TEST(DigitalReportCase, EachMethodAsTheReportDescribesIt) {
  const Mode m{2.88, 0.0};
  auto run = [&](DigitalMethod method) {
    return must(design_digital(Family::kZvd, {m}, MultiMode::kConvolve, spec_for(m), 0.1, method));
  };
  const DigitalShaper nearest = run(DigitalMethod::kNearest);
  const DigitalShaper split = run(DigitalMethod::kSplit);
  const DigitalShaper extrap = run(DigitalMethod::kExtrapolate);
  // "moved to the closest digital time step ... will alter the frequency that the sequence will
  // eliminate": 0, 0.1736, 0.3472 s -> steps 0, 2, 3; no longer zero at 2.88 Hz.
  ASSERT_EQ(nearest.steps.size(), 3u);
  EXPECT_EQ(nearest.steps[1].step, 2);
  EXPECT_EQ(nearest.steps[2].step, 3);
  EXPECT_GT(nearest.report[0].residual, 0.3);
  // Murphy-Watanabe split, renormalised: five impulses, exact zero at 2.88 Hz, unity gain.
  ASSERT_EQ(split.steps.size(), 5u);
  EXPECT_LT(split.report[0].residual, 1e-14);
  EXPECT_NEAR(split.sequence.gain(), 1.0, 1e-14);
  // Rappole's linear split: five impulses, unity gain, but not zero at 2.88 Hz when
  // f_sample / f_vibration is as low as 3.5 (ours: 6.4 % residual).
  ASSERT_EQ(extrap.steps.size(), 5u);
  EXPECT_NEAR(extrap.sequence.gain(), 1.0, 1e-14);
  EXPECT_GT(extrap.report[0].residual, 0.05);
  EXPECT_LT(extrap.report[0].residual, 0.08);
}

TEST(DigitalReportCase, RespacingKeepsTheInsensitivity) {
  // "The sequence found by changing the time spacing of the three-impulse sequence has good
  // insensitivity to modeling errors, but no longer eliminates the desired frequency": spacing
  // 0.1736 s -> 2 steps (0.2 s), so it cancels 2.88 * 0.1736 / 0.2 = 2.5 Hz exactly with the
  // continuous ZVD's insensitivity 0.2871 around it.
  const Mode m{2.88, 0.0};
  const DigitalShaper d = must(design_digital(Family::kZvd, {m}, MultiMode::kConvolve, spec_for(m),
                                              0.1, DigitalMethod::kRespace));
  ASSERT_EQ(d.steps.size(), 3u);
  EXPECT_EQ(d.steps[1].step, 2);
  EXPECT_EQ(d.steps[2].step, 4);
  EXPECT_NEAR(d.report[0].cancelled_frequency_hz, 2.5, 1e-6);
  const auto cont = insensitivity(d.continuous->sequence, m.frequency_hz, m.zeta);
  ASSERT_TRUE(d.report[0].insensitivity_at_cancelled.has_value());
  EXPECT_NEAR(d.report[0].insensitivity_at_cancelled->width, cont->width, 1e-6);
  EXPECT_FALSE(d.report[0].insensitivity.has_value());  // 2.88 Hz itself is no longer cancelled
  // Uneven sequences are refused.
  const Mode dm{2.0, 0.1};
  EXPECT_THROW((void)design_digital(Family::kEi, {dm}, MultiMode::kConvolve, spec_for(dm), 0.01,
                                    DigitalMethod::kRespace),
               std::invalid_argument);
}

// ---- Rotary table (FIGS. 41-45, Table 10): 2.34 Hz zeta 0.10 and 3.90 Hz zeta 0.01 at 250 Hz.
// ----

TEST(DigitalReportCase, RotaryTableNineImpulsesVersusTwoFiveImpulseSequences) {
  const std::vector<Mode> modes{{2.34, 0.10}, {3.90, 0.01}};
  const ShaperSpec spec = spec_for(modes[0]);
  for (DigitalMethod method : {DigitalMethod::kExact, DigitalMethod::kMatrix}) {
    SCOPED_TRACE(std::string(to_string(method)));
    const DigitalShaper nine =
        must(design_digital(Family::kZvd, modes, MultiMode::kDirect, spec, 0.004, method));
    const DigitalShaper two_fives =
        must(design_digital(Family::kZvd, modes, MultiMode::kConvolve, spec, 0.004, method));
    // Report: "the nine-impulse digital sequence is 0.644 sec. long, while the two five-impulse
    // digital sequences take 0.692 sec." Both to the printed 3 decimals (the grid is 4 ms).
    EXPECT_EQ(nine.steps.size(), 9u);
    EXPECT_NEAR(nine.sequence.duration_s(), 0.644, 1e-12);
    EXPECT_NEAR(two_fives.sequence.duration_s(), 0.692, 1e-12);
    for (const ConstraintCheck& c : nine.checks) EXPECT_LE(c.residual, 1e-9) << c.name;
    for (const ConstraintCheck& c : two_fives.checks) EXPECT_LE(c.residual, 1e-9) << c.name;
  }
  // Each five-impulse sequence alone: 0.432 s and 0.260 s; the convolution has 25 impulses
  // ("when convolved together, the two five-impulse digital sequences result in one
  // twenty-five impulse sequence").
  const DigitalShaper a = must(design_digital(Family::kZvd, {modes[0]}, MultiMode::kConvolve,
                                              spec_for(modes[0]), 0.004, DigitalMethod::kExact));
  const DigitalShaper b = must(design_digital(Family::kZvd, {modes[1]}, MultiMode::kConvolve,
                                              spec_for(modes[1]), 0.004, DigitalMethod::kExact));
  EXPECT_EQ(a.steps.size(), 5u);
  EXPECT_EQ(b.steps.size(), 5u);
  EXPECT_NEAR(a.sequence.duration_s(), 0.432, 1e-12);
  EXPECT_NEAR(b.sequence.duration_s(), 0.260, 1e-12);
  EXPECT_EQ(convolve_grid(a.steps, b.steps).size(), 25u);
}

// ---- Properties over seeded random cases. ----

TEST(DigitalProperties, ExactMeetsConstraintsSitsOnTheGridAndIsMinimal) {
  const unsigned seed = 20261214;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> freq(0.5, 20.0), zeta(0.0, 0.25), per(4.0, 40.0);
  const Family families[] = {Family::kZv, Family::kZvd, Family::kZvdd, Family::kZvddd};
  int undecided = 0;
  for (int c = 0; c < 60; ++c) {
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(c));
    const Family fam = families[c % 4];
    std::vector<Mode> modes{{freq(rng), zeta(rng)}};
    if (c % 3 == 0) modes.push_back({modes[0].frequency_hz * (1.3 + c % 5 * 0.4), zeta(rng)});
    double top = 0;
    for (const Mode& m : modes) top = std::max(top, m.frequency_hz);
    const double dt = 1.0 / (top * per(rng));  // 4 to 40 samples per period of the top mode
    const DigitalShaper d = must(design_digital(fam, modes, MultiMode::kDirect, spec_for(modes[0]),
                                                dt, DigitalMethod::kExact));
    ASSERT_FALSE(d.steps.empty());
    for (const ConstraintCheck& chk : d.checks) EXPECT_LE(chk.residual, 1e-9) << chk.name;
    EXPECT_EQ(d.steps.front().step, 0);
    for (std::size_t k = 0; k < d.steps.size(); ++k) {
      EXPECT_GT(d.steps[k].amplitude, 0.0);
      EXPECT_EQ(d.sequence[k].time_s, static_cast<double>(d.steps[k].step) * dt);  // on the grid
    }
    // Minimal: N - 1 steps are infeasible. The NNLS residual there stays far above the
    // feasibility threshold (1e-10), and where it is not tiny the Farkas certificate y proves it:
    // M^T y <= max_dual for every column and sum a = 1 for any feasible a, so a feasible a would
    // give b^T y = a^T M^T y <= max_dual; b^T y > max_dual is a contradiction. Below a residual
    // of 1e-6 (|y|^2 near the rounding of the products) the certificate is not decidable in
    // floating point; those cases are counted and must stay rare.
    GridConstraints gc;
    gc.modes = modes;
    gc.derivatives = fam == Family::kZv     ? 0
                     : fam == Family::kZvd  ? 1
                     : fam == Family::kZvdd ? 2
                                            : 3;
    const std::int64_t n = d.steps.back().step + 1;
    const GridFeasibility shorter = grid_feasibility(gc, dt, n - 1);
    EXPECT_FALSE(shorter.feasible);
    EXPECT_GT(shorter.residual_norm, 1e-9);
    if (shorter.residual_norm > 1e-6)
      EXPECT_GT(shorter.gap, std::max(0.0, shorter.max_dual))
          << "gap " << shorter.gap << " max_dual " << shorter.max_dual << " residual "
          << shorter.residual_norm;
    else
      ++undecided;
    EXPECT_TRUE(grid_feasibility(gc, dt, n).feasible);
  }
  EXPECT_LE(undecided, 6) << "of 60 cases";
  std::printf("minimality certificates undecidable in double: %d of 60\n", undecided);
}

namespace {
// Independent of the NNLS: by Caratheodory, M a = b has a solution a >= 0 on steps 0..n-1 iff one
// exists on some `rows` of them (a basic solution). Enumerates every such subset, solves the square
// system by Gaussian elimination with partial pivoting and returns the least negative amplitude of
// the best basic solution that meets the system to 1e-9 (>= -tol means feasible).
double best_basic_solution(const GridConstraints& gc, double dt, std::int64_t n) {
  std::vector<std::int64_t> all(static_cast<std::size_t>(n));
  for (std::int64_t k = 0; k < n; ++k) all[static_cast<std::size_t>(k)] = k;
  const GridSystem full = grid_system(gc, dt, all);
  const std::size_t r = full.rows;
  double best = -1e300;
  std::vector<std::size_t> pick(r);
  for (std::size_t i = 0; i < r; ++i) pick[i] = i;
  if (static_cast<std::size_t>(n) < r) return best;
  while (true) {
    std::vector<double> a(r * (r + 1));
    for (std::size_t i = 0; i < r; ++i) {
      for (std::size_t j = 0; j < r; ++j) a[i * (r + 1) + j] = full.m[i * full.cols + pick[j]];
      a[i * (r + 1) + r] = full.b[i];
    }
    bool singular = false;
    for (std::size_t c = 0; c < r && !singular; ++c) {
      std::size_t p = c;
      for (std::size_t i = c + 1; i < r; ++i)
        if (std::abs(a[i * (r + 1) + c]) > std::abs(a[p * (r + 1) + c])) p = i;
      if (std::abs(a[p * (r + 1) + c]) < 1e-13) {
        singular = true;
        break;
      }
      for (std::size_t j = 0; j <= r; ++j) std::swap(a[c * (r + 1) + j], a[p * (r + 1) + j]);
      for (std::size_t i = 0; i < r; ++i)
        if (i != c) {
          const double f = a[i * (r + 1) + c] / a[c * (r + 1) + c];
          for (std::size_t j = c; j <= r; ++j) a[i * (r + 1) + j] -= f * a[c * (r + 1) + j];
        }
    }
    if (!singular) {
      double least = 1e300;
      for (std::size_t i = 0; i < r; ++i)
        least = std::min(least, a[i * (r + 1) + r] / a[i * (r + 1) + i]);
      best = std::max(best, least);
    }
    // next combination of r out of n
    std::size_t i = r;
    while (i > 0 && pick[i - 1] == static_cast<std::size_t>(n) - r + i - 1) --i;
    if (i == 0) break;
    ++pick[i - 1];
    for (std::size_t j = i; j < r; ++j) pick[j] = pick[j - 1] + 1;
  }
  return best;
}
}  // namespace

TEST(DigitalProperties, MinimumLengthAgreesWithBruteForceBasicSolutions) {
  // Small grids (<= 40 steps), ZV (3 rows) and ZVD (5 rows): the exact N is the smallest N whose
  // best basic solution is non-negative, found without the NNLS.
  const unsigned seed = 77;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> freq(1.0, 10.0), zeta(0.0, 0.2), per(3.0, 16.0);
  for (int c = 0; c < 24; ++c) {
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(c));
    const Mode m{freq(rng), zeta(rng)};
    const double dt = 1.0 / (m.frequency_hz * per(rng));
    const Family fam = c % 2 ? Family::kZvd : Family::kZv;
    const DigitalShaper d = must(
        design_digital(fam, {m}, MultiMode::kConvolve, spec_for(m), dt, DigitalMethod::kExact));
    const std::int64_t n = d.steps.back().step + 1;
    ASSERT_LE(n, 40);
    const GridConstraints& gc = d.grid_constraints.at(0);
    EXPECT_GE(best_basic_solution(gc, dt, n), -1e-12);
    EXPECT_LT(best_basic_solution(gc, dt, n - 1), -1e-12);
  }
}

TEST(DigitalProperties, SplitKeepsZeroVibrationAndExtrapolateKeepsGainAndCentroid) {
  const unsigned seed = 99;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> freq(0.5, 20.0), zeta(0.0, 0.25), per(3.0, 50.0);
  const Family families[] = {Family::kZv, Family::kZvd, Family::kMzv, Family::kEi, Family::kEi2};
  for (int c = 0; c < 50; ++c) {
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(c));
    const Mode m{freq(rng), zeta(rng)};
    const double dt = 1.0 / (m.frequency_hz * per(rng));
    const Family fam = families[c % 5];
    const Shaper s = *design(fam, spec_for(m));
    const DigitalShaper split = must(
        design_digital(fam, {m}, MultiMode::kConvolve, spec_for(m), dt, DigitalMethod::kSplit));
    const DigitalShaper ex = must(design_digital(fam, {m}, MultiMode::kConvolve, spec_for(m), dt,
                                                 DigitalMethod::kExtrapolate));
    EXPECT_NEAR(split.sequence.gain(), 1.0, 1e-12);
    // The split preserves the vibration vector at the mode: same residual as the continuous
    // shaper there, relative to the (rescaled) gain. Zero for the zero-vibration families.
    const double v_cont = residual_vibration(s.sequence, m.frequency_hz, m.zeta);
    const double v_split = residual_vibration(split.sequence, m.frequency_hz, m.zeta);
    if (fam == Family::kZv || fam == Family::kZvd || fam == Family::kMzv || fam == Family::kEi2)
      EXPECT_LT(v_split, 1e-12);
    else
      EXPECT_NEAR(v_split, v_cont, 0.1 * v_cont);  // EI keeps its V, up to the gain rescale
    EXPECT_NEAR(ex.sequence.gain(), 1.0, 1e-12);
    EXPECT_NEAR(ex.sequence.centroid_s(), s.sequence.centroid_s(), 1e-12);
    for (const GridImpulse& g : ex.steps) EXPECT_GT(g.amplitude, 0.0);
  }
}

TEST(DigitalProperties, NearestKeepsTheInsensitivityWidth) {
  // Rounding moves each impulse by at most dt/2; the curve keeps its shape around the
  // frequency it now cancels. With >= 400 samples per period the width at 5 % is kept to 5 %.
  // (Not for EI: its humps sit exactly at 5 %, so any perturbation can cut the band at a hump.)
  const unsigned seed = 5;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> freq(0.5, 20.0), zeta(0.0, 0.2), per(400.0, 1600.0);
  // Not ZVDD either: its cubic floor makes the 5 % edges move far for a small perturbation.
  const Family families[] = {Family::kZv, Family::kZvd, Family::kMzv};
  for (int c = 0; c < 40; ++c) {
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(c));
    const Mode m{freq(rng), zeta(rng)};
    const Family fam = families[c % 3];
    const double dt = 1.0 / (m.frequency_hz * per(rng));
    const Shaper s = *design(fam, spec_for(m));
    const DigitalShaper d = must(
        design_digital(fam, {m}, MultiMode::kConvolve, spec_for(m), dt, DigitalMethod::kNearest));
    const auto cont = insensitivity(s.sequence, m.frequency_hz, m.zeta);
    ASSERT_TRUE(cont.has_value());
    ASSERT_TRUE(d.report[0].insensitivity_at_cancelled.has_value());
    EXPECT_NEAR(d.report[0].insensitivity_at_cancelled->width, cont->width, 0.05 * cont->width);
    EXPECT_NEAR(d.sequence.gain(), 1.0, 1e-12);
  }
}

TEST(DigitalProperties, EveryMethodTendsToTheContinuousShaperAsDtShrinks) {
  const unsigned seed = 31;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> freq(0.5, 10.0), zeta(0.0, 0.2);
  for (int c = 0; c < 8; ++c) {
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(c));
    const Mode m{freq(rng), zeta(rng)};
    const Family fam = c % 2 == 0 ? Family::kZv : Family::kZvd;
    const Shaper s = *design(fam, spec_for(m));
    for (DigitalMethod method :
         {DigitalMethod::kNearest, DigitalMethod::kRespace, DigitalMethod::kSplit,
          DigitalMethod::kExtrapolate, DigitalMethod::kExact, DigitalMethod::kMatrix}) {
      SCOPED_TRACE(std::string(to_string(method)));
      for (double per : {20.0, 80.0, 320.0, 1280.0}) {
        const double dt = 1.0 / (m.frequency_hz * per);
        const DigitalShaper d =
            must(design_digital(fam, {m}, MultiMode::kConvolve, spec_for(m), dt, method));
        const double dist = curve_distance(d.sequence, s.sequence, m);
        // Every method moves an impulse by at most one step: the curve moves by O(f dt).
        EXPECT_LT(dist, 20.0 / per) << "samples per period " << per;
        EXPECT_LT(std::abs(d.sequence.duration_s() - s.sequence.duration_s()), 1.0001 * dt);
      }
    }
  }
}

TEST(DigitalProperties, ExactSolvesThreeModesTogether) {
  // Beyond the report's two-mode scripts: three modes' ZV constraints on the grid.
  const std::vector<Mode> modes{{1.0, 0.02}, {2.7, 0.05}, {4.1, 0.0}};
  const DigitalShaper d = must(design_digital(Family::kZv, modes, MultiMode::kDirect,
                                              spec_for(modes[0]), 0.01, DigitalMethod::kExact));
  EXPECT_FALSE(d.continuous.has_value());  // design() has no direct three-mode ZV
  for (const ConstraintCheck& c : d.checks) EXPECT_LE(c.residual, 1e-9) << c.name;
  for (const DigitalModeReport& r : d.report) EXPECT_LT(r.residual, 1e-9);
  const DigitalShaper conv = must(design_digital(Family::kZv, modes, MultiMode::kConvolve,
                                                 spec_for(modes[0]), 0.01, DigitalMethod::kExact));
  EXPECT_LE(d.sequence.duration_s(), conv.sequence.duration_s());
}

TEST(DigitalProperties, ExactEiKeepsTouchdownsAndTheBandAndIsMinimal) {
  // Digital EI: zero at the continuous EI's touchdown frequencies, residual <= V (polygon of 8
  // sides: <= 0.924 V) at 4 (Q + 1) + 1 frequencies between them. The 5 % band of the result is
  // at least 98 % of the continuous one's (ours: wider in every case we looked at).
  const unsigned seed = 4242;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> freq(0.5, 10.0), zeta(0.0, 0.15), per(5.0, 60.0);
  const Family families[] = {Family::kEi, Family::kEi2, Family::kEi3};
  for (int c = 0; c < 12; ++c) {
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(c));
    const Mode m{freq(rng), zeta(rng)};
    const double dt = 1.0 / (m.frequency_hz * per(rng));
    const Family fam = families[c % 3];
    const DigitalShaper d = must(
        design_digital(fam, {m}, MultiMode::kConvolve, spec_for(m), dt, DigitalMethod::kExact));
    ASSERT_FALSE(d.steps.empty());
    std::size_t touchdowns = 0, limited = 0;
    for (const ConstraintCheck& chk : d.checks) {
      EXPECT_LE(chk.residual, 1e-9) << chk.name;
      touchdowns += chk.name.find("touchdown") != std::string::npos;
      limited += chk.name.find("<= V") != std::string::npos;
    }
    EXPECT_GE(touchdowns, 2u);
    EXPECT_GE(limited, static_cast<std::size_t>(4 * ((c % 3) + 2) + 1));  // + cutting planes
    const auto cont = insensitivity(d.continuous->sequence, m.frequency_hz, m.zeta);
    ASSERT_TRUE(cont.has_value());
    ASSERT_TRUE(d.report[0].insensitivity.has_value()) << d.report[0].insensitivity_reason;
    EXPECT_GE(d.report[0].insensitivity->width, 0.98 * cont->width);
    EXPECT_LE(d.report[0].residual, 0.05 + 1e-9);
    // Minimal: one step fewer is infeasible for the same constraints.
    ASSERT_EQ(d.grid_constraints.size(), 1u);
    const GridConstraints& gc = d.grid_constraints[0];
    const GridFeasibility shorter = grid_feasibility(gc, dt, d.steps.back().step);
    EXPECT_FALSE(shorter.feasible);
    EXPECT_GT(shorter.residual_norm, 1e-9);
  }
}

TEST(DigitalProperties, ExactEiForTwoModesTogetherAndConvolved) {
  const std::vector<Mode> modes{{2.0, 0.05}, {3.5, 0.05}};
  const DigitalShaper direct = must(design_digital(
      Family::kEi, modes, MultiMode::kDirect, spec_for(modes[0]), 0.01, DigitalMethod::kExact));
  const DigitalShaper conv = must(design_digital(Family::kEi, modes, MultiMode::kConvolve,
                                                 spec_for(modes[0]), 0.01, DigitalMethod::kExact));
  for (const DigitalShaper* d : {&direct, &conv}) {
    for (const ConstraintCheck& c : d->checks) EXPECT_LE(c.residual, 1e-9) << c.name;
    for (const DigitalModeReport& r : d->report) {
      EXPECT_LE(r.residual, 0.05 + 1e-9);
      EXPECT_TRUE(r.insensitivity.has_value());
    }
  }
  EXPECT_EQ(direct.grid_constraints.size(), 1u);
  EXPECT_EQ(conv.grid_constraints.size(), 2u);
  // Solving both modes together is shorter than convolving (ours: 0.75 s vs 0.83 s).
  EXPECT_LT(direct.sequence.duration_s(), conv.sequence.duration_s());
}

TEST(DigitalReport, CancelledFrequencyOfAStretchedShaper) {
  // A ZV shaper for 2 Hz evaluated as if designed for 2.2 Hz cancels 2 Hz: the 1-D minimiser
  // must find it to 1e-8 relative.
  const ImpulseSequence zv2 = design(Family::kZv, spec_for({2.0, 0.0}))->sequence;
  const auto r = digital_report(zv2, {{2.2, 0.0}});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NEAR(r[0].cancelled_frequency_hz, 2.0, 2e-8);
  EXPECT_LT(r[0].cancelled_residual, 1e-7);
  EXPECT_GT(r[0].residual, 0.1);
}

TEST(DigitalGrid, FromGridAndConvolveGrid) {
  const std::vector<GridImpulse> a{{0, 0.5}, {3, 0.5}}, b{{0, 0.25}, {2, 0.5}, {3, 0.25}};
  const auto c = convolve_grid(a, b);
  ASSERT_EQ(c.size(), 5u);  // steps 0, 2, 3 (merged: 0.25*0.5 + 0.5*0.25), 5, 6
  EXPECT_EQ(c[2].step, 3);
  EXPECT_DOUBLE_EQ(c[2].amplitude, 0.25);
  const ImpulseSequence s = from_grid(c, 0.01);
  EXPECT_DOUBLE_EQ(s.last_time_s(), 6 * 0.01);
  EXPECT_THROW(from_grid({{-1, 1.0}}, 0.01), std::invalid_argument);
  EXPECT_THROW(from_grid({}, 0.01), std::invalid_argument);
}

TEST(DigitalGrid, ReportStepsOfEq13) {
  // t = 0.1736 s, dt = 0.1: 0, floor(t/dt) = 1, 2, floor(2t/dt) = 3, 4.
  const ImpulseSequence zvd = design(Family::kZvd, spec_for({2.88, 0.0}))->sequence;
  EXPECT_EQ(report_digital_steps(zvd, 0.1), (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
  GridConstraints gc;
  gc.modes = {{2.88, 0.0}};
  gc.derivatives = 1;
  EXPECT_FALSE(solve_on_steps(gc, 0.1, {0, 1, 2}).has_value());  // not square
}

TEST(DigitalFixedPoint, GainExactErrorBelowOneUnit) {
  const unsigned seed = 8;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> freq(0.5, 10.0), zeta(0.0, 0.2), per(5.0, 100.0);
  for (int c = 0; c < 30; ++c) {
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(c));
    const Mode m{freq(rng), zeta(rng)};
    const double dt = 1.0 / (m.frequency_hz * per(rng));
    const DigitalShaper d =
        must(design_digital(c % 2 ? Family::kZvd : Family::kEi, {m}, MultiMode::kConvolve,
                            spec_for(m), dt, DigitalMethod::kExact));
    for (int bits : {8, 12, 16}) {
      const FixedPointSequence fp = to_fixed_point(d.steps, dt, bits);
      std::int64_t sum = 0;
      for (std::int64_t a : fp.amplitudes) sum += a;
      EXPECT_EQ(sum, std::int64_t{1} << bits);  // unity gain exactly in integers
      std::size_t j = 0;
      for (const GridImpulse& g : d.steps) {
        const double unit = std::ldexp(1.0, -bits);
        if (j < fp.steps.size() && fp.steps[j] == g.step) {
          EXPECT_LT(std::abs(static_cast<double>(fp.amplitudes[j]) * unit - g.amplitude), unit);
          ++j;
        } else {
          EXPECT_LT(g.amplitude, unit);  // dropped: quantised to 0
        }
      }
      // |R| moves by at most sum |delta a| < N units.
      const double bound = static_cast<double>(d.steps.size()) * std::ldexp(1.0, -bits);
      EXPECT_LE(residual_vibration(fp.sequence, m.frequency_hz, m.zeta),
                residual_vibration(d.sequence, m.frequency_hz, m.zeta) + bound);
    }
  }
  EXPECT_THROW(to_fixed_point({{0, 1.0}}, 0.01, 0), std::invalid_argument);
  EXPECT_THROW(to_fixed_point({{0, 1e-6}, {1, -1e-6 + 1e-9}}, 0.01, 4), std::invalid_argument);
}

// ---- Bad input. ----

TEST(DigitalInput, RejectsBadDtAndUnsupportedFamilies) {
  const Mode m{2.0, 0.05};
  auto call = [&](Family fam, double dt, DigitalMethod method) {
    return [=] { (void)design_digital(fam, {m}, MultiMode::kConvolve, spec_for(m), dt, method); };
  };
  EXPECT_NE(message_of(call(Family::kZv, 0.0, DigitalMethod::kExact)).find("dt_s = 0"),
            std::string::npos);
  EXPECT_NE(message_of(call(Family::kZv, -0.1, DigitalMethod::kNearest)).find("dt_s = -0.1"),
            std::string::npos);
  EXPECT_NE(message_of(call(Family::kZv, NAN, DigitalMethod::kSplit)).find("dt_s"),
            std::string::npos);
  EXPECT_NE(message_of(call(Family::kZv, INFINITY, DigitalMethod::kSplit)).find("dt_s"),
            std::string::npos);
  // Half the damped period of 2 Hz is 0.2503 s: 0.3 s cannot hold a shaper for the mode.
  const std::string big = message_of(call(Family::kZvd, 0.3, DigitalMethod::kExact));
  EXPECT_NE(big.find("dt_s = 0.3 s must be < half the damped period"), std::string::npos) << big;
  // A grid too fine for the step limit.
  EXPECT_NE(message_of(call(Family::kZvd, 1e-7, DigitalMethod::kExact)).find("grid steps"),
            std::string::npos);
  // exact re-solves the positive families' constraints only; matrix the zero-vibration ones.
  const std::string neg = message_of(call(Family::kNegZvd, 0.01, DigitalMethod::kExact));
  EXPECT_NE(neg.find("family negzvd is not supported"), std::string::npos) << neg;
  const std::string ei = message_of(call(Family::kEi, 0.01, DigitalMethod::kMatrix));
  EXPECT_NE(ei.find("family ei is not supported"), std::string::npos) << ei;
  EXPECT_NE(message_of(call(Family::kNegZv, 0.01, DigitalMethod::kMatrix)).find("negzv"),
            std::string::npos);
  EXPECT_NE(message_of([] { (void)parse_digital_method("round"); }).find("nearest, respace, split"),
            std::string::npos);
  EXPECT_EQ(parse_digital_method("extrapolate"), DigitalMethod::kExtrapolate);
}
