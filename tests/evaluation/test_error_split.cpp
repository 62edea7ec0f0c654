// The mean square contour error split into the shaper's own part (the shaped command's
// distance from the shape: what a rigid stage would show) and the vibration part (response
// about the command), and issue 7's EI-vs-ZVD claim under 20 % frequency error made precise.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "quell/core/units.hpp"
#include "quell/evaluation/sweep.hpp"
#include "quell_test/seeded.hpp"

namespace quell::evaluation {
namespace {

constexpr std::uint32_t kSeed = 20261214;

dynamics::MachineModel rigid_stage() {
  return dynamics::MachineModel{{dynamics::AxisModel{}, dynamics::AxisModel{}}};
}

StudyCase base_case(StudyShape shape, shaping::Family family, double freq) {
  StudyCase c;
  c.shape = shape;
  c.ratio = 1.5;
  c.shaper = family;
  c.true_over_model = freq;
  c.servo_rate_hz = 500.0;
  if (shape == StudyShape::kScan) c.cycles_per_shape = 3.0;
  return c;
}

TEST(ErrorSplit, ShapingPartIsTheContourErrorOfARigidStage) {
  // The same shaped command on a rigid stage: the response is the command, so its whole
  // contour error (computed by the shape's own scorer) is the flexible case's shaping part.
  StudyWorkspace ws;
  for (StudyShape shape : {StudyShape::kCircle, StudyShape::kSquare, StudyShape::kScan})
    for (shaping::Family f : {shaping::Family::kZvd, shaping::Family::kEi}) {
      StudyCase c = base_case(shape, f, 0.8);
      SCOPED_TRACE(c.label());
      const StudyScores flexible = *score_study_case(c, ws);
      c.plant = rigid_stage();
      const StudyScores rigid = *score_study_case(c, ws);
      EXPECT_EQ(rigid.split.vibration_ms_m2, 0.0);
      EXPECT_EQ(rigid.split.shaping_ms_m2, flexible.split.shaping_ms_m2);
      EXPECT_NEAR(rigid.split.contour_ms_m2, rigid.split.shaping_ms_m2,
                  1e-9 * rigid.split.shaping_ms_m2);
      EXPECT_NEAR(rigid.contour.rms_m * rigid.contour.rms_m, rigid.split.shaping_ms_m2,
                  1e-9 * rigid.split.shaping_ms_m2);
      EXPECT_GT(rigid.split.shaping_ms_m2, 0.0);  // corner rounding, the radius shrink
      EXPECT_GT(flexible.split.vibration_ms_m2, 0.0);
    }
}

TEST(ErrorSplit, PartsRecomputedFromTheTrajectories) {
  // From run_study_case's trajectories, independently of the fused scoring: the vibration part
  // is the mean |response - command|^2 and the total is the mean squared contour_errors().
  for (StudyShape shape : {StudyShape::kCircle, StudyShape::kSquare}) {
    const StudyCase c = base_case(shape, shaping::Family::kEi, 1.2);
    SCOPED_TRACE(c.label());
    const StudyResult r = *run_study_case(c);
    const auto [first, last] = window_range(r.response, r.window);
    ASSERT_GT(last, first);
    double vib = 0.0, shp = 0.0, tot = 0.0;
    const std::vector<double> e = contour_errors(r.response, r.desired, r.window);
    ASSERT_EQ(e.size(), last - first);
    for (std::size_t k = first; k < last; ++k) {
      const double dx = r.response.axes[0][k] - r.command.axes[0][k];
      const double dy = r.response.axes[1][k] - r.command.axes[1][k];
      vib += dx * dx + dy * dy;
      const geometry::Point p(r.command.axes[0][k], r.command.axes[1][k]);
      shp += std::pow(r.desired.closest(p).distance_m, 2);
      tot += e[k - first] * e[k - first];
    }
    const auto n = static_cast<double>(last - first);
    EXPECT_NEAR(r.split.vibration_ms_m2, vib / n, 1e-12 * vib / n);
    EXPECT_NEAR(r.split.shaping_ms_m2, shp / n, 1e-9 * shp / n);
    EXPECT_NEAR(r.split.contour_ms_m2, tot / n, 1e-9 * tot / n);
  }
}

TEST(ErrorSplit, TriangleInequalityAndUnshapedHasNoShapingPart) {
  // Seeded cases: d(response, shape) <= d(command, shape) + |response - command| per sample, so
  // (Minkowski) sqrt(total) <= sqrt(shaping) + sqrt(vibration). Unshaped, the command is on
  // the shape: the shaping part is rounding only and the vibration part is the whole error.
  StudyWorkspace ws;
  const std::vector<std::optional<shaping::Family>> families{
      std::nullopt, shaping::Family::kZv, shaping::Family::kZvd, shaping::Family::kEi};
  for (int k = 0; k < 24; ++k) {
    SCOPED_TRACE(quell_test::trace("ErrorSplit", kSeed, k));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(k));
    StudyCase c;
    c.shape =
        k % 3 == 0 ? StudyShape::kCircle : (k % 3 == 1 ? StudyShape::kSquare : StudyShape::kScan);
    c.shaper = families[static_cast<std::size_t>(k / 3) % families.size()];
    c.ratio = quell_test::uniform(rng, 1.0, 2.0);
    c.zeta = quell_test::uniform(rng, 0.0, 0.1);
    c.cycles_per_shape = quell_test::uniform(rng, 3.0, 20.0);
    c.departure_angle_rad = quell_test::uniform(rng, 0.0, kPi / 2);
    c.true_over_model = quell_test::uniform(rng, 0.7, 1.3);
    c.servo_rate_hz = 200.0;
    const StudyScores s = *score_study_case(c, ws);
    EXPECT_LE(
        std::sqrt(s.split.contour_ms_m2),
        (std::sqrt(s.split.shaping_ms_m2) + std::sqrt(s.split.vibration_ms_m2)) * (1.0 + 1e-12));
    if (!c.shaper) {
      EXPECT_LT(s.split.shaping_ms_m2, 1e-24);
      // The error across the path is at most the whole displacement about the command.
      EXPECT_LE(s.split.contour_ms_m2, s.split.vibration_ms_m2 * (1.0 + 1e-12));
    }
  }
}

TEST(ErrorSplit, EiVibrationBelowZvdAtTwentyPercentForTheReportsParameters) {
  // Issue 7, "Done when": EI's mean square error under 20 % frequency error is below ZVD's for
  // the report's parameters. Made precise over robustness_grid (f1 = 1 Hz, r 1 and 1.5,
  // zeta 0 and 0.05, 15 and 17 cycles per shape, departure 0 and 30 deg, freq 0.8 and 1.2):
  // in every condition EI's vibration part (response about the shaped command) is below
  // ZVD's, while the shaping part (the shaped command's own error, the same at both
  // frequencies) favours ZVD, whose shorter shaper rounds corners and shrinks circles less.
  // The whole-record mean square error, the sum of both and their cross term, is NOT below
  // ZVD's everywhere: each shaper wins some conditions (docs/trajectory-study.md).
  for (StudyShape shape : {StudyShape::kSquare, StudyShape::kCircle}) {
    SCOPED_TRACE(std::string(to_string(shape)));
    const StudyGrid g = robustness_grid(shape);
    ASSERT_EQ(g.axes.back().parameter, SweepParameter::kShaper);
    ASSERT_EQ(g.axes.back().values, (std::vector<std::string>{"zvd", "ei"}));
    const std::vector<SweepRow> rows = run_sweep(g);
    ASSERT_EQ(rows.size(), 64u);
    std::size_t ei_total_lower = 0;
    for (std::size_t i = 0; i < rows.size(); i += 2) {
      ASSERT_TRUE(rows[i].scores && rows[i + 1].scores) << rows[i].study.label();
      const ErrorSplit& z = rows[i].scores->split;
      const ErrorSplit& e = rows[i + 1].scores->split;
      const std::string where =
          rows[i].study.label() +
          " cycles=" + parameter_value(rows[i].study, SweepParameter::kCycles) +
          " angle=" + parameter_value(rows[i].study, SweepParameter::kDepartureDeg) +
          " zeta=" + parameter_value(rows[i].study, SweepParameter::kZeta) + " (mm^2): ";
      auto mm2 = [](double v) { return std::to_string(v * 1e6); };
      EXPECT_LT(e.vibration_ms_m2, z.vibration_ms_m2)
          << where << "vibration part EI " << mm2(e.vibration_ms_m2) << " vs ZVD "
          << mm2(z.vibration_ms_m2);
      EXPECT_GT(e.shaping_ms_m2, z.shaping_ms_m2)
          << where << "shaping part EI " << mm2(e.shaping_ms_m2) << " vs ZVD "
          << mm2(z.shaping_ms_m2);
      ei_total_lower += e.contour_ms_m2 < z.contour_ms_m2;
    }
    EXPECT_GT(ei_total_lower, 0u);
    EXPECT_LT(ei_total_lower, rows.size() / 2)
        << "EI's whole-record mean square error is below ZVD's in every condition: update the "
           "docs, which say it is not";
  }
}

}  // namespace
}  // namespace quell::evaluation
