// Shaper selection: bands, scores recomputed independently, each priority's order, multi-mode
// candidates, and the recommendation checked on the true modes.

#include <algorithm>
#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "quell/identify/recommend.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell_test/message.hpp"

namespace {

using namespace quell::identify;
using ::testing::HasSubstr;

TEST(Bands, TakeTheLargerOfKSigmaAndTheFloors) {
  SelectionOptions o;
  const auto b = uncertainty_bands({{10.0, 0.05, 0.1, 0.001}, {4.0, 0.1, 0.0, 0.0}}, o);
  ASSERT_EQ(b.size(), 2u);                      // sorted by frequency
  EXPECT_DOUBLE_EQ(b[0].f_low_hz, 4.0 - 0.04);  // 1 % floor
  EXPECT_DOUBLE_EQ(b[0].zeta_low, 0.1 - 0.02);  // 20 % floor
  EXPECT_DOUBLE_EQ(b[1].f_low_hz, 10.0 - 0.3);  // 3 sigma
  EXPECT_DOUBLE_EQ(b[1].f_high_hz, 10.0 + 0.3);
  EXPECT_DOUBLE_EQ(b[1].zeta_high, 0.05 + 0.01);  // 20 % of 0.05 > 3 x 0.001 and 0.005
  EXPECT_EQ(quell_test::message_of([] {
              (void)uncertainty_bands({{-1.0, 0.0}}, {});
            }),
            "identify::uncertainty_bands: modes[0].frequency_hz = -1 Hz must be finite and > 0");
  EXPECT_EQ(quell_test::message_of([] { (void)parse_priority("fast"); }),
            "identify::parse_priority: priority = 'fast' is not one of shortest, robust, contour");
}

void expect_scores_recomputed(const Recommendation& r) {
  for (const Candidate& c : r.ranked) {
    double worst = 0;
    for (const ModeBand& b : r.bands)
      for (double z : {b.zeta_low, b.mode.zeta, b.zeta_high})
        for (int i = 0; i <= 400; ++i) {
          const double f = b.f_low_hz + (b.f_high_hz - b.f_low_hz) * i / 400.0;
          worst = std::max(worst, quell::shaping::residual_vibration(c.shaper.sequence, f, z));
        }
    // The scored worst is refined beyond the 401-point scan: never below it.
    EXPECT_GE(c.worst_residual, worst - 1e-12) << c.name;
    EXPECT_LE(c.worst_residual, worst + 1e-3) << c.name;
    EXPECT_EQ(c.passes, c.worst_residual <= r.options.vibration_limit) << c.name;
    EXPECT_DOUBLE_EQ(c.duration_s, c.shaper.sequence.last_time_s());
  }
}

TEST(Recommend, ShortestPutsTheShortestPassingDesignFirst) {
  SelectionOptions o;
  o.predict_contour = false;
  auto r = recommend({{8.0, 0.03, 0.02, 0.001}}, o);
  ASSERT_TRUE(r) << r.error().reason;
  ASSERT_TRUE(r->has_passing());
  expect_scores_recomputed(*r);
  const Candidate& best = r->ranked.front();
  for (const Candidate& c : r->ranked) {
    if (c.passes) {
      EXPECT_LE(best.duration_s, c.duration_s + 1e-15) << c.name;
    }
  }
  // Passing designs come before failing ones.
  bool seen_fail = false;
  for (const Candidate& c : r->ranked) {
    if (!c.passes) seen_fail = true;
    if (seen_fail) {
      EXPECT_FALSE(c.passes) << c.name;
    }
  }
}

TEST(Recommend, RobustOrdersByWorstResidual) {
  SelectionOptions o;
  o.priority = Priority::kRobust;
  o.predict_contour = false;
  auto r = recommend({{8.0, 0.03, 0.2, 0.005}}, o);
  ASSERT_TRUE(r);
  for (std::size_t i = 1; i < r->ranked.size(); ++i)
    EXPECT_LE(r->ranked[i - 1].worst_residual, r->ranked[i].worst_residual + 1e-4);
  // A 7.5 % band (3 x 0.2 Hz): the winner is one of the insensitive designs, not zv.
  EXPECT_NE(r->ranked.front().name, "zv");
}

TEST(Recommend, ContourOrdersPassingDesignsByPredictedContourError) {
  SelectionOptions o;
  o.priority = Priority::kContour;
  auto r = recommend({{5.0, 0.05, 0.01, 0.001}}, o);
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->unshaped_contour.has_value());
  double last = 0;
  for (const Candidate& c : r->ranked) {
    ASSERT_TRUE(c.contour.has_value());
    if (!c.passes) break;
    EXPECT_GE(c.contour->worst_m(), last - 1e-15) << c.name;
    last = c.contour->worst_m();
    EXPECT_GT(c.contour->corner_max_m, 0.0);
  }
  // A shaped 5 Hz corner at 5 periods per leg rings less than the unshaped one.
  EXPECT_LT(r->ranked.front().contour->circle_max_m, r->unshaped_contour->circle_max_m);
}

TEST(Recommend, SeveralModesGetConvolvedDirectAndBandDesigns) {
  SelectionOptions o;
  o.predict_contour = false;
  auto r = recommend({{10.0, 0.02, 0.01, 0.001}, {11.5, 0.02, 0.01, 0.001}}, o);
  ASSERT_TRUE(r);
  expect_scores_recomputed(*r);
  std::vector<std::string> names;
  for (const auto& c : r->ranked) names.push_back(c.name);
  EXPECT_THAT(names, ::testing::Contains("zvd (direct)"));
  EXPECT_THAT(names, ::testing::Contains("zv (convolved)"));
  EXPECT_THAT(names, ::testing::Contains("si band"));
  // The recommended shaper meets the limit at both true modes.
  const auto& seq = r->ranked.front().shaper.sequence;
  EXPECT_LE(quell::shaping::residual_vibration(seq, 10.0, 0.02), 0.05);
  EXPECT_LE(quell::shaping::residual_vibration(seq, 11.5, 0.02), 0.05);
  const std::string table = ranking_table(*r);
  EXPECT_THAT(table, HasSubstr("priority shortest"));
  EXPECT_THAT(table, HasSubstr("zvd (direct)"));
}

}  // namespace
