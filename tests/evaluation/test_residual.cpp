// evaluation::residual_after: vibration left once the command has come to rest.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "quell/core/units.hpp"
#include "quell/dynamics/simulate.hpp"
#include "quell/evaluation/contour.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/apply.hpp"
#include "quell/shaping/design.hpp"
#include "quell_test/message.hpp"

namespace quell::evaluation {
namespace {

// A 2-axis command ramping from 0 to (0.3, -0.2) over [0, rest_s] on dt = 0.01 s, and a
// response that (before rest) is far off and (after rest, tau = t - rest) oscillates about
// the final point as (ax e^{-sigma tau} cos(w tau), ay e^{-sigma tau} sin(w tau)).
struct Case {
  Trajectory command;
  Trajectory response;
};

Case oscillating(double rest_s, double ax, double ay, double sigma, double f_hz, std::size_t n) {
  const double dt = 0.01, xf = 0.3, yf = -0.2;
  Case c{{0.0, dt, {std::vector<double>(n), std::vector<double>(n)}},
         {0.0, dt, {std::vector<double>(n), std::vector<double>(n)}}};
  for (std::size_t k = 0; k < n; ++k) {
    const double t = dt * static_cast<double>(k);
    const double s = std::min(1.0, t / rest_s);
    c.command.axes[0][k] = xf * s;
    c.command.axes[1][k] = yf * s;
    if (t < rest_s) {
      c.response.axes[0][k] = 5.0;  // far from the final point: must not count
      c.response.axes[1][k] = -5.0;
    } else {
      const double tau = t - rest_s, env = std::exp(-sigma * tau);
      c.response.axes[0][k] = xf + ax * env * std::cos(kTwoPi * f_hz * tau);
      c.response.axes[1][k] = yf + ay * env * std::sin(kTwoPi * f_hz * tau);
    }
  }
  return c;
}

TEST(ResidualAfter, KnownAmplitudeOfAnUndampedOscillation) {
  // 1 Hz at dt = 0.01 s: the cos peak (ax) is sampled at tau = 0, the sin peak (ay) at
  // tau = 0.25 s. The 2-D distance peaks at the larger semi-axis.
  const Case c = oscillating(2.0, 0.02, 0.01, 0.0, 1.0, 600);
  const ResidualStats r = residual_after(c.response, c.command, 2.0);
  EXPECT_EQ(r.rest_s, 2.0);
  ASSERT_EQ(r.per_axis_max_m.size(), 2u);
  EXPECT_NEAR(r.per_axis_max_m[0], 0.02, 1e-15);
  EXPECT_NEAR(r.per_axis_max_m[1], 0.01, 1e-15);
  EXPECT_NEAR(r.max_m, 0.02, 1e-15);
}

TEST(ResidualAfter, DecayingOscillationPeaksAtRest) {
  const Case c = oscillating(1.5, 0.004, 0.008, 0.7, 2.0, 500);
  const ResidualStats r = residual_after(c.response, c.command, 1.5);
  EXPECT_NEAR(r.per_axis_max_m[0], 0.004, 1e-15);  // tau = 0
  // sin peak at tau = 0.125 s (not on the grid); the nearest samples are tau = 0.12, 0.13.
  const double y_peak = 0.008 * std::exp(-0.7 * 0.12) * std::sin(kTwoPi * 2.0 * 0.12);
  EXPECT_NEAR(r.per_axis_max_m[1], y_peak, 1e-15);
  EXPECT_GT(r.max_m, 0.008 * std::exp(-0.7 * 0.13));
  EXPECT_LT(r.max_m, 0.008);
}

TEST(ResidualAfter, WindowStartsAtTheFirstSampleAtOrAfterRest) {
  Case c = oscillating(2.0, 0.02, 0.01, 0.5, 1.0, 600);
  // rest_s = 2.005 lies between samples 200 (t = 2.0, the x peak) and 201 (tau = 0.01 s):
  // the x maximum is then sample 201's, 0.02 e^{-0.005} cos(0.02 pi).
  const ResidualStats later = residual_after(c.response, c.command, 2.005);
  EXPECT_EQ(later.rest_s, 2.005);
  EXPECT_NEAR(later.per_axis_max_m[0], 0.02 * std::exp(-0.005) * std::cos(kTwoPi * 0.01), 1e-15);
  // rest_s before the record: every sample, including the far-off ones (5, -5), measured
  // from the command's final point (0.3, -0.2), not from where the command then was.
  const ResidualStats early = residual_after(c.response, c.command, -1.0);
  EXPECT_NEAR(early.per_axis_max_m[0], 4.7, 1e-12);
  EXPECT_NEAR(early.per_axis_max_m[1], 4.8, 1e-12);
  EXPECT_NEAR(early.max_m, std::hypot(4.7, 4.8), 1e-12);
  // A spike just before rest is ignored; one at the last sample is counted.
  c.response.axes[0][199] = 100.0;
  EXPECT_NEAR(residual_after(c.response, c.command, 2.0).max_m, 0.02, 1e-15);
  c.response.axes[1][599] = c.command.axes[1].back() + 0.5;
  EXPECT_NEAR(residual_after(c.response, c.command, 2.0).per_axis_max_m[1], 0.5, 1e-15);
  // rest_s just before the last sample (t = 5.99 s): that sample alone.
  const ResidualStats last = residual_after(c.response, c.command, 5.985);
  EXPECT_NEAR(last.per_axis_max_m[1], 0.5, 1e-15);
  EXPECT_NEAR(last.per_axis_max_m[0], 0.02 * std::exp(-0.5 * 3.99) * std::cos(kTwoPi * 3.99),
              1e-15);
}

TEST(ResidualAfter, ThreeAxesUseTheEuclideanNorm) {
  const Trajectory cmd{0.0, 0.1, {{0, 1, 1}, {0, 2, 2}, {0, 3, 3}}};
  const Trajectory resp{0.0, 0.1, {{0, 1, 1.03}, {0, 2, 2.04}, {0, 3, 3.12}}};
  const ResidualStats r = residual_after(resp, cmd, 0.2);
  ASSERT_EQ(r.per_axis_max_m.size(), 3u);
  EXPECT_NEAR(r.per_axis_max_m[2], 0.12, 1e-15);
  EXPECT_NEAR(r.max_m, 0.13, 1e-15);  // sqrt(0.03^2 + 0.04^2 + 0.12^2)
}

TEST(ResidualAfter, CrossCheckWithSimulatedShapedStep) {
  // Analytic vs simulated: an undamped spring-only mode (y = 1 - cos w t after a unit step)
  // rings with amplitude 1 about the step; after a shaped step it rings with amplitude V, the
  // percentage vibration of the shaper (DIGEST section 2). Sampling at 1 kHz moves the
  // sampled peaks by (w dt)^2 / 8 = 5e-6 relative; the first-order hold of the shaped
  // command between off-grid impulse times by a similar amount: tolerance 1e-4 relative.
  const double f = 1.0, dt = 1e-3;
  const dynamics::AxisModel mode{{{f, 0.0, 1.0}}, dynamics::ModeForm::kSpringOnly};
  Signal step{0.0, dt, std::vector<double>(5001, 1.0)};
  step.values[0] = 0.0;
  const Signal plain = dynamics::simulate(mode, step);
  const ResidualStats r0 =
      residual_after(Trajectory{0.0, dt, {plain.values}}, Trajectory{0.0, dt, {step.values}}, 0.0);
  EXPECT_NEAR(r0.max_m, 1.0, 1e-4);
  for (shaping::Family fam : {shaping::Family::kEi, shaping::Family::kZv, shaping::Family::kZvd}) {
    SCOPED_TRACE(std::string(shaping::to_string(fam)));
    shaping::ShaperSpec spec;
    spec.mode = {f, 0.0};
    spec.vtol = 0.05;
    const auto sh = shaping::design(fam, spec);
    ASSERT_TRUE(sh.has_value());
    Signal shaped = shaping::apply(sh->sequence, step);
    shaped.values.resize(step.size());
    const Signal resp = dynamics::simulate(mode, shaped);
    // The sampled step rises over its first dt, so the shaped one is at rest from t_n + dt.
    const ResidualStats r =
        residual_after(Trajectory{0.0, dt, {resp.values}}, Trajectory{0.0, dt, {shaped.values}},
                       sh->sequence.last_time_s() + dt);
    const double v = shaping::residual_vibration(sh->sequence, f, 0.0);
    EXPECT_NEAR(r.max_m, v, 1e-4 * (v + 1e-3));
    EXPECT_NEAR(r.max_m / r0.max_m, v, 1e-4 * (v + 1e-3));
  }
}

TEST(ResidualAfter, RejectsBadInputWithMessages) {
  const Trajectory cmd{0.0, 0.1, {{0, 1, 1}, {0, 1, 1}}};
  const Trajectory shorter{0.0, 0.1, {{0, 1}, {0, 1}}};
  const Trajectory one_axis{0.0, 0.1, {{0, 1, 1}}};
  EXPECT_INVALID(residual_after(shorter, cmd, 0.0),
                 "evaluation::residual_after: response and command must have the same axes and "
                 "samples");
  EXPECT_INVALID(residual_after(one_axis, cmd, 0.0),
                 "evaluation::residual_after: response and command must have the same axes and "
                 "samples");
  EXPECT_INVALID(residual_after(cmd, cmd, 100.0),
                 "evaluation::residual_after: no sample at or after rest_s = 100 s");
  EXPECT_INVALID(residual_after(cmd, cmd, std::numeric_limits<double>::quiet_NaN()),
                 "evaluation::residual_after: rest_s = nan s must be finite");
  Trajectory bad = cmd;
  bad.axes[0][1] = std::numeric_limits<double>::infinity();
  EXPECT_INVALID(residual_after(bad, cmd, 0.0),
                 "evaluation::residual_after: response.axes[0][1] = inf must be finite");
  EXPECT_INVALID(residual_after(cmd, bad, 0.0),
                 "evaluation::residual_after: command.axes[0][1] = inf must be finite");
}

}  // namespace
}  // namespace quell::evaluation

TEST(ResidualAfter, ResponseAndCommandMustShareTheTimeGrid) {
  quell::Trajectory response{0.0, 0.01, {{0.0, 1.0, 1.0}}};
  quell::Trajectory command{0.0, 0.02, {{0.0, 1.0, 1.0}}};
  EXPECT_THROW((void)quell::evaluation::residual_after(response, command, 0.0),
               std::invalid_argument);
  command.dt_s = 0.01;
  command.t0_s = 0.5;
  EXPECT_THROW((void)quell::evaluation::residual_after(response, command, 0.0),
               std::invalid_argument);
  command.t0_s = 0.0;
  EXPECT_NO_THROW((void)quell::evaluation::residual_after(response, command, 0.0));
}
