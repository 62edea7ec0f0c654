// The SI warm-start table (si_table.hpp): that it is what the solver gives at its nodes, that
// its interpolated starts give the cold path's answers, and that it is used.

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "quell/shaping/analysis.hpp"
#include "quell/shaping/band.hpp"
#include "quell/shaping/si_table.hpp"

namespace qs = quell::shaping;

namespace {

std::string at(double I, double z, double v) {
  std::string s = "I ";
  s += std::to_string(I);
  s += " zeta ";
  s += std::to_string(z);
  s += " vtol ";
  s += std::to_string(v);
  return s;
}

// The length (s) of the SI solve_si gave before the table: the cold fast path's, else
// SLSQP's; negative when neither answers.
double cold_length(double f, double z, double v, double I) {
  if (auto c = qs::si_fast_active_set(z, v, I)) return c->impulses.back().time_s / f;
  auto s = qs::solve_si(f, z, v, I, qs::BandSolver::kSlsqp);
  return s ? s->objective : -1.0;
}

}  // namespace

namespace {

// Whether two settled sets are one: the same rows, impulses and humps to 1e-9.
bool same_set(const qs::SiActiveSet& a, const qs::SiActiveSet& b) {
  if (a.impulses.size() != b.impulses.size() || a.humps.size() != b.humps.size() ||
      a.low_edge != b.low_edge || a.high_edge != b.high_edge)
    return false;
  for (std::size_t k = 0; k < a.impulses.size(); ++k)
    if (!(std::abs(a.impulses[k].time_s - b.impulses[k].time_s) < 1e-9 &&
          std::abs(a.impulses[k].amplitude - b.impulses[k].amplitude) < 1e-9))
      return false;
  for (std::size_t k = 0; k < a.humps.size(); ++k)
    if (!(std::abs(a.humps[k] - b.humps[k]) < 1e-9)) return false;
  return true;
}

}  // namespace

TEST(SiTable, EveryNodeIsTheColdFastPathOrSettlesItself) {
  // The table is generated from the solver (scripts/make-si-table.sh); a change to the SI fast
  // path that moves any node's answer must regenerate it. A node the cold path answers holds
  // that answer; one it leaves empty may hold a set continued from a neighbour, which must be
  // a settled fast answer there (solved again from itself, it stays).
  const qs::SiTableAxes ax = qs::si_table_axes();
  ASSERT_EQ(ax.insensitivity.size() * ax.vtol.size() * ax.zeta.size(), 2960U);
  int cold_answers = 0, continued = 0, mismatched = 0;
  for (std::size_t z = 0; z < ax.zeta.size(); ++z)
    for (std::size_t v = 0; v < ax.vtol.size(); ++v)
      for (std::size_t i = 0; i < ax.insensitivity.size(); ++i) {
        const double I = ax.insensitivity[i], zeta = ax.zeta[z], vtol = ax.vtol[v];
        const auto cold = qs::si_fast_active_set(zeta, vtol, I);
        const auto node = qs::si_table_node(i, v, z);
        bool ok = true;
        if (cold) {
          ++cold_answers;
          ok = node && !node->continued && same_set(*cold, *node);
        } else if (node) {
          ++continued;
          const auto again = qs::si_fast_active_set_from(*node, zeta, vtol, I);
          ok = node->continued && again && same_set(*again, *node);
        }
        if (!ok && ++mismatched <= 5) {
          ADD_FAILURE() << at(I, zeta, vtol) << ": the table's node is not the solver's answer; "
                        << "run scripts/make-si-table.sh";
        }
      }
  EXPECT_EQ(mismatched, 0);
  // At generation: 2020 cold answers, 651 continued; the other 289 nodes have no fast answer.
  EXPECT_EQ(cold_answers, 2020);
  EXPECT_EQ(continued, 651);
}

TEST(SiTable, ContinuedNodesAreNoLongerThanSlsqp) {
  // The generator keeps a continued set only when it is no longer than SLSQP's answer at the
  // node; a seeded sample of them is checked again.
  const qs::SiTableAxes ax = qs::si_table_axes();
  std::mt19937 rng(20261222);
  std::uniform_int_distribution<std::size_t> pick_i(0, ax.insensitivity.size() - 1),
      pick_v(0, ax.vtol.size() - 1), pick_z(0, ax.zeta.size() - 1);
  int checked = 0;
  for (int tries = 0; tries < 4000 && checked < 30; ++tries) {
    const std::size_t i = pick_i(rng), v = pick_v(rng), z = pick_z(rng);
    const auto node = qs::si_table_node(i, v, z);
    if (!node || !node->continued) continue;
    ++checked;
    const double I = ax.insensitivity[i], zeta = ax.zeta[z], vtol = ax.vtol[v];
    const auto s = qs::solve_si(1.0, zeta, vtol, I, qs::BandSolver::kSlsqp);
    if (s) {
      EXPECT_LE(node->impulses.back().time_s, s->objective * (1 + 1e-9)) << at(I, zeta, vtol);
    }
    // And it holds the band.
    const qs::ImpulseSequence seq(node->impulses);
    const qs::BandPeak peak = qs::band_peak(seq, zeta, 1 - I / 2, 1 + I / 2);
    EXPECT_LE(peak.residual, vtol + 1e-9) << at(I, zeta, vtol);
  }
  EXPECT_EQ(checked, 30);
}

TEST(SiTable, StartAtANodeIsThatNode) {
  const qs::SiTableAxes ax = qs::si_table_axes();
  for (const auto& [i, v, z] : {std::tuple{std::size_t{3}, std::size_t{6}, std::size_t{1}},
                                std::tuple{std::size_t{12}, std::size_t{4}, std::size_t{0}},
                                std::tuple{std::size_t{20}, std::size_t{8}, std::size_t{2}}}) {
    const auto node = qs::si_table_node(i, v, z);
    ASSERT_TRUE(node.has_value()) << i << " " << v << " " << z;
    const auto s = qs::si_table_starts(ax.zeta[z], ax.vtol[v], ax.insensitivity[i]);
    ASSERT_FALSE(s.empty());
    // The node has weight 1: its set comes first, and its start is the node.
    ASSERT_EQ(s[0].impulses.size(), node->impulses.size());
    for (std::size_t k = 0; k < s[0].impulses.size(); ++k) {
      EXPECT_NEAR(s[0].impulses[k].time_s, node->impulses[k].time_s, 1e-12);
      EXPECT_NEAR(s[0].impulses[k].amplitude, node->impulses[k].amplitude, 1e-12);
    }
    ASSERT_EQ(s[0].humps.size(), node->humps.size());
    for (std::size_t k = 0; k < s[0].humps.size(); ++k)
      EXPECT_NEAR(s[0].humps[k], node->humps[k], 1e-12);
  }
}

TEST(SiTable, StartsInterpolateWithinOneSet) {
  // Midway between I nodes 0.47 and 0.51 (V 0.06, zeta 0.04: on nodes), both holding one set:
  // the start is the mean of the two, and the only one.
  const qs::SiTableAxes ax = qs::si_table_axes();
  const std::size_t i = 11, v = 5, z = 1;
  const auto a = qs::si_table_node(i, v, z), b = qs::si_table_node(i + 1, v, z);
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a->impulses.size(), b->impulses.size());
  ASSERT_EQ(a->humps.size(), b->humps.size());
  const double I = 0.5 * (ax.insensitivity[i] + ax.insensitivity[i + 1]);
  const auto s = qs::si_table_starts(ax.zeta[z], ax.vtol[v], I);
  ASSERT_EQ(s.size(), 1U);
  for (std::size_t k = 0; k < a->impulses.size(); ++k)
    EXPECT_NEAR(s[0].impulses[k].time_s, 0.5 * (a->impulses[k].time_s + b->impulses[k].time_s),
                1e-12);
  // Across a change of set (I 0.03: two impulses, 0.07: three, at V 0.0294, zeta 0) both
  // sets are offered, the nearer node's first.
  const auto mixed = qs::si_table_starts(0.0, ax.vtol[3], 0.04);
  ASSERT_EQ(mixed.size(), 2U);
  EXPECT_EQ(mixed[0].impulses.size(), 2U);
  EXPECT_EQ(mixed[1].impulses.size(), 3U);
}

TEST(SiTable, NoStartOutsideTheGrid) {
  const qs::SiTableAxes ax = qs::si_table_axes();
  EXPECT_TRUE(qs::si_table_starts(0.0, 0.05, 0.5 * ax.insensitivity.front()).empty());
  EXPECT_TRUE(qs::si_table_starts(0.0, 0.05, ax.insensitivity.back() + 0.01).empty());
  EXPECT_TRUE(qs::si_table_starts(0.0, 0.5 * ax.vtol.front(), 0.3).empty());
  EXPECT_TRUE(qs::si_table_starts(ax.zeta.back() + 0.01, 0.05, 0.3).empty());
  EXPECT_FALSE(qs::si_table_starts(0.05, 0.05, 0.3).empty());
  EXPECT_THROW((void)qs::si_table_node(ax.insensitivity.size(), 0, 0), std::out_of_range);
  EXPECT_THROW((void)qs::si_fast_active_set(0.0, 0.3, 0.3), std::invalid_argument);
  EXPECT_THROW((void)qs::si_fast_active_set(-0.1, 0.05, 0.3), std::invalid_argument);
  EXPECT_THROW((void)qs::si_fast_active_set(0.0, 0.05, 2.0), std::invalid_argument);
}

TEST(SiTable, WarmStartsGiveTheColdAnswersOnSeededRequests) {
  // Random requests over the table's range at random frequencies: solve_si (table first)
  // against what it gave without the table (cold fast path, else SLSQP). At generation, over
  // 1200 other requests (seeds 1-3, 400 each), no length was longer (two were shorter than
  // SLSQP's, by 2e-5 and 1e-6 relative; the rest equal to 1e-9), and in 20 the table path found
  // a verified shaper where neither other path did. Here the old paths answer 114 of the 120,
  // the table path 115, 108 of them from the warm start (84 before the continued nodes).
  const unsigned seed = 20261222;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> freq(0.3, 30.0), width(0.03, 1.47),
      log_level(std::log(0.0101), std::log(0.25)), damping(0.0, 0.28);
  constexpr int kCases = 120;
  int warm = 0, both = 0;
  for (int k = 0; k < kCases; ++k) {
    const double f = freq(rng), I = width(rng), v = std::exp(log_level(rng)), z = damping(rng);
    const std::string where = "seed " + std::to_string(seed) + " case " + std::to_string(k) +
                              ": f " + std::to_string(f) + " " + at(I, z, v);
    const auto a = qs::solve_si(f, z, v, I);
    const double ref = cold_length(f, z, v, I);
    if (!a) {
      EXPECT_LT(ref, 0.0) << where << ": the cold path answers, the table path not";
      continue;
    }
    warm += a->warm_start ? 1 : 0;
    // Every answer holds the whole band.
    const qs::BandPeak peak = qs::band_peak(a->sequence, z, (1 - I / 2) * f, (1 + I / 2) * f);
    EXPECT_LE(peak.residual, v + 1e-9) << where;
    EXPECT_NEAR(a->sequence.gain(), 1.0, 1e-12) << where;
    if (ref < 0.0) continue;
    ++both;
    EXPECT_LE(a->objective, ref * (1 + 1e-9)) << where << (a->warm_start ? " (warm)" : "");
    EXPECT_NEAR(a->objective, ref, 1e-4 * ref) << where << (a->warm_start ? " (warm)" : "");
  }
  EXPECT_GE(both, 100);
  EXPECT_GE(warm, 105) << "the warm start settled in " << warm << " of " << kCases;
}

TEST(SiTable, BenchGridSettlesFromTheTable) {
  // bench/bench_design.cpp's BM_Design_Si grid: no point of it is a node except zeta = 0. The
  // warm start settled in 27 of the 30 at generation (I 0.05 at V 0.03 did not: the cold path
  // answers those three); fewer means the table or its use went wrong.
  int warm = 0;
  for (const double I : {0.05, 0.2, 0.3, 0.5, 0.8})
    for (const double z : {0.0, 0.05, 0.1})
      for (const double v : {0.03, 0.05}) {
        const auto a = qs::solve_si(1.0, z, v, I);
        ASSERT_TRUE(a.has_value()) << at(I, z, v);
        EXPECT_TRUE(a->active_set) << at(I, z, v);
        warm += a->warm_start ? 1 : 0;
      }
  EXPECT_GE(warm, 27);
}
