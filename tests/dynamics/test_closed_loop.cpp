// The discrete position loop with a shaper inside (report FIGS. 76-78): alpha = 1 against the
// reference shaped outside the loop, margins in the report's Cases 1 and 2, the margins against
// the closed-loop poles, the frequency response against a simulated sinusoid, refusals.
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "quell/dynamics/closed_loop.hpp"
#include "quell/dynamics/rotary_table.hpp"
#include "quell/dynamics/vibration.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/apply.hpp"
#include "quell/shaping/design.hpp"

using namespace quell::dynamics;
using quell::shaping::Impulse;
using quell::shaping::ImpulseSequence;
using ::testing::HasSubstr;

namespace {

constexpr double kPi = std::numbers::pi;

// A damped ZV on the grid: impulses 1/(1+K), K/(1+K) at steps 0 and n, designed for the mode
// whose damped half period is n dt (K = exp(-zeta pi / sqrt(1 - zeta^2))).
ImpulseSequence grid_zv(int n, double dt, double zeta) {
  const double k = std::exp(-zeta * kPi / std::sqrt(1 - zeta * zeta));
  return ImpulseSequence({{0.0, 1 / (1 + k)}, {n * dt, k / (1 + k)}});
}

// Table + payload (two-mass chain with a damper), PD on the table at 1 kHz.
LoopSettings pd(double kp, double kd) {
  LoopSettings s;
  s.servo_rate_hz = 1000.0;
  s.gains = {kp, 0.0, kd};
  return s;
}
StateSpace table_payload() {
  return n_mass_chain({{1.0, 0.2}, {80.0}, {0.3}});
}

std::vector<double> ramp_move(std::size_t n, double dt) {
  std::vector<double> r(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = k * dt;
    r[k] = t < 1.0 ? 0.5 * (1 - std::cos(kPi * t)) : 1.0;
  }
  return r;
}

}  // namespace

TEST(ClosedLoop, AlphaOneEqualsShapingOutsideTheLoop) {
  const double dt = 1e-3;
  // Two ZVs convolved (a ZVD-like grid shaper) for the payload mode near 3.2 Hz.
  const ImpulseSequence s =
      quell::shaping::convolve(grid_zv(156, dt, 0.05), grid_zv(156, dt, 0.05));
  LoopSettings inside = pd(400.0, 40.0);
  inside.shaper = s;
  inside.alpha = 1.0;
  inside.gains.ki = 50.0;
  LoopSettings plain = inside;
  plain.shaper.reset();
  const auto a = ClosedLoop::create(table_payload(), inside);
  const auto b = ClosedLoop::create(table_payload(), plain);
  ASSERT_TRUE(a) << a.error().reason;
  ASSERT_TRUE(b);
  const std::vector<double> r = ramp_move(4000, dt);
  const quell::Signal shaped = quell::shaping::apply(s, quell::Signal{0.0, dt, r});
  std::vector<double> pre(shaped.values.begin(), shaped.values.begin() + 4000);
  const LoopResponse ya = a->simulate(r), yb = b->simulate(pre);
  double worst = 0.0, scale = 0.0;
  for (std::size_t o = 0; o < ya.outputs.size(); ++o)
    for (std::size_t k = 0; k < r.size(); ++k) {
      worst = std::max(worst, std::abs(ya.outputs[o][k] - yb.outputs[o][k]));
      scale = std::max(scale, std::abs(yb.outputs[o][k]));
    }
  EXPECT_LT(worst, 1e-10 * scale) << "worst " << worst << " of " << scale;
  // And alpha = 1 gives the nominal margins exactly (the loop gain is C P).
  const LoopMargins ma = a->margins(), mb = b->margins();
  ASSERT_TRUE(ma.phase_margin_deg && mb.phase_margin_deg);
  EXPECT_NEAR(*ma.phase_margin_deg, *mb.phase_margin_deg, 1e-9);
}

TEST(ClosedLoop, Case1ShaperFarAboveTheBandwidthKeepsTheMargins) {
  // Report Case 1: a 200 Hz (damped) ZV inside a 1 Hz PD loop at 2 kHz on a non-collocated
  // two-mass plant (feedback on the payload) whose 20 Hz resonance sets the gain margin. Alpha = 0.
  const double m1 = 1.0, m2 = 0.2, mu = m1 * m2 / (m1 + m2), w = 2 * kPi * 20.0;
  const double k = mu * w * w, c = 2 * 0.05 * std::sqrt(k * mu), wc = 2 * kPi * 1.0;
  const StateSpace plant = n_mass_chain({{m1, m2}, {k}, {c}});
  LoopSettings nominal;
  nominal.servo_rate_hz = 2000.0;
  nominal.gains = {1.2 * wc * wc, 0.0, 1.2 * 2 * 0.7 * wc};
  nominal.feedback_output = "x2_m";
  LoopSettings shaped = nominal;
  shaped.shaper = grid_zv(5, 5e-4, 0.05);  // damped half period 2.5 ms: f_d = 200 Hz
  const LoopMargins n = ClosedLoop::create(plant, nominal)->margins();
  const LoopMargins s = ClosedLoop::create(plant, shaped)->margins();
  ASSERT_TRUE(n.phase_margin_deg && s.phase_margin_deg && n.bandwidth_hz && s.bandwidth_hz);
  ASSERT_TRUE(n.gain_margin && s.gain_margin);
  EXPECT_LT(*n.bandwidth_hz, 5.0);  // 200 Hz is 40 x the bandwidth
  EXPECT_NEAR(*n.phase_crossover_hz, 20.0, 0.5);
  EXPECT_NEAR(*s.phase_margin_deg, *n.phase_margin_deg, 0.05 * *n.phase_margin_deg);
  EXPECT_NEAR(*s.bandwidth_hz, *n.bandwidth_hz, 0.05 * *n.bandwidth_hz);
  EXPECT_NEAR(*s.gain_margin, *n.gain_margin, 0.05 * *n.gain_margin);
  EXPECT_TRUE(n.stable && s.stable);
}

TEST(ClosedLoop, Case1DoesNotProtectAGainMarginAboveTheShapedFrequency) {
  // A discrete PD around a rigid mass has its phase crossover near Nyquist (250 Hz here), above
  // a 100 Hz shaper: phase margin and bandwidth stay within 5 %, the gain margin does not.
  const StateSpace mass = n_mass_chain({{1.0}, {}, {}});
  const double wc = 2 * kPi * 1.0;
  LoopSettings nominal = pd(wc * wc, 2 * 0.7 * wc);
  LoopSettings shaped = nominal;
  shaped.shaper = grid_zv(5, 1e-3, 0.05);
  const LoopMargins n = ClosedLoop::create(mass, nominal)->margins();
  const LoopMargins s = ClosedLoop::create(mass, shaped)->margins();
  ASSERT_TRUE(n.phase_margin_deg && s.phase_margin_deg && n.gain_margin && s.gain_margin);
  EXPECT_NEAR(*s.phase_margin_deg, *n.phase_margin_deg, 0.05 * *n.phase_margin_deg);
  EXPECT_NEAR(*s.bandwidth_hz, *n.bandwidth_hz, 0.05 * *n.bandwidth_hz);
  EXPECT_GT(*n.phase_crossover_hz, 100.0);
  EXPECT_LT(*s.gain_margin, 0.9 * *n.gain_margin);
  EXPECT_TRUE(s.stable);
}

TEST(ClosedLoop, Case2ShaperWithinTheBandwidthCostsMarginAndAlphaRestoresIt) {
  // Report Case 2: the shaped frequency (about 2 Hz) inside the loop's bandwidth.
  const StateSpace mass = n_mass_chain({{1.0}, {}, {}});
  const double wc = 2 * kPi * 2.0;
  LoopSettings s = pd(wc * wc, 2 * 0.7 * wc);
  const LoopMargins nominal = ClosedLoop::create(mass, s)->margins();
  s.shaper = grid_zv(250, 1e-3, 0.05);
  double previous = 0.0;
  for (double alpha : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    s.alpha = alpha;
    const auto cl = ClosedLoop::create(mass, s);
    ASSERT_TRUE(cl) << cl.error().reason;
    const LoopMargins m = cl->margins();
    ASSERT_TRUE(m.phase_margin_deg);
    if (alpha == 0.0) {
      EXPECT_LT(*m.phase_margin_deg, 0.8 * *nominal.phase_margin_deg);
    }
    previous = *m.phase_margin_deg;
    // L = C P [(1 - alpha) S + alpha], checked at a few frequencies.
    for (double f : {0.3, 2.0, 11.0}) {
      const GridShaper g(*s.shaper, 1e-3);
      const auto expect = cl->controller_response(f) * cl->plant_response(f) *
                          ((1 - alpha) * g.response(f) + alpha);
      EXPECT_LT(std::abs(cl->loop_gain(f) - expect), 1e-12 * std::abs(expect));
    }
  }
  EXPECT_NEAR(previous, *nominal.phase_margin_deg, 1e-9);
}

TEST(ClosedLoop, GainMarginPutsAPoleOnTheUnitCircle) {
  // Independent paths: margins from the frequency scan, poles from the state matrix.
  LoopSettings s = pd(400.0, 40.0);
  s.shaper = grid_zv(156, 1e-3, 0.05);
  for (double alpha : {0.0, 0.5}) {
    s.alpha = alpha;
    const LoopMargins m = ClosedLoop::create(table_payload(), s)->margins();
    ASSERT_TRUE(m.gain_margin) << alpha;
    ASSERT_TRUE(m.stable);
    LoopSettings edge = s;
    edge.gains.kp *= *m.gain_margin;
    edge.gains.kd *= *m.gain_margin;
    const LoopMargins e = ClosedLoop::create(table_payload(), edge)->margins();
    EXPECT_NEAR(e.max_pole_magnitude, 1.0, 1e-6) << alpha;
  }
}

TEST(ClosedLoop, SimulatedSinusoidMatchesTheClosedLoopResponse) {
  LoopSettings s = pd(400.0, 40.0);
  s.shaper = grid_zv(156, 1e-3, 0.05);
  s.alpha = 0.5;
  const auto cl = ClosedLoop::create(table_payload(), s);
  const double f = 1.25, dt = 1e-3;
  std::vector<double> r(20000);
  for (std::size_t k = 0; k < r.size(); ++k) r[k] = std::sin(2 * kPi * f * k * dt);
  const LoopResponse y = cl->simulate(r);
  // Steady state over the last 8 periods (6400 samples): amplitude and phase by correlation.
  std::complex<double> acc = 0.0;
  for (std::size_t k = r.size() - 6400; k < r.size(); ++k)
    acc += y.outputs[0][k] * std::polar(1.0, -2 * kPi * f * k * dt);
  const std::complex<double> measured = acc * 2.0 / 6400.0 * std::complex<double>(0, 1);
  EXPECT_LT(std::abs(measured - cl->closed_loop_response(f)), 1e-6);
}

TEST(ClosedLoop, SaturationLimitsTheEffort) {
  LoopSettings s = pd(400.0, 40.0);
  s.effort_limit = 5.0;
  const LoopResponse y = ClosedLoop::create(table_payload(), s)->simulate(ramp_move(3000, 1e-3));
  EXPECT_GT(y.saturated_samples, 0u);
  for (double u : y.effort) EXPECT_LE(std::abs(u), 5.0);
  EXPECT_NEAR(y.outputs[0].back(), 1.0, 1e-3);
}

TEST(ClosedLoop, RefusesUnrealisableInversesAndOffGridShapers) {
  LoopSettings s = pd(400.0, 40.0);
  s.alpha = 0.5;
  s.shaper = ImpulseSequence({{0.0, 0.5}, {0.1, 0.5}});  // undamped ZV: zeros on |z| = 1
  const auto undamped = ClosedLoop::create(table_payload(), s);
  ASSERT_FALSE(undamped);
  EXPECT_THAT(undamped.error().reason, HasSubstr("on the unit circle"));
  s.shaper = ImpulseSequence({{0.0, 1.0}, {0.05, -2.0}, {0.1, 2.0}});  // negative: outside
  const auto negative = ClosedLoop::create(table_payload(), s);
  ASSERT_FALSE(negative);
  EXPECT_THAT(negative.error().reason, HasSubstr("outside the unit circle"));
  s.alpha = 0.0;  // inside the loop without the inverse: allowed
  EXPECT_TRUE(ClosedLoop::create(table_payload(), s));
  s.shaper = ImpulseSequence({{0.0, 0.5}, {0.1005, 0.5}});
  EXPECT_THAT([&] { (void)ClosedLoop::create(table_payload(), s); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("integer steps")));
  s.shaper.reset();
  s.alpha = 1.5;
  EXPECT_THAT([&] { (void)ClosedLoop::create(table_payload(), s); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("alpha = 1.5")));
  s.alpha = 0.0;
  s.feedback_output = "force_n";
  EXPECT_THAT([&] { (void)ClosedLoop::create(table_payload(), s); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("algebraic loop")));
}

TEST(Vibration, FftAmplitudeAndSettlingOfClosedForms) {
  const double dt = 0.002, f = 2.0;
  quell::Signal s{0.0, dt, {}};
  for (int k = 0; k < 3000; ++k)
    s.values.push_back(1.0 + 0.3 * std::sin(2 * kPi * f * k * dt + 0.4));
  // 1000 samples = 2 s = 4 whole periods: the magnitude is the amplitude exactly.
  EXPECT_NEAR(fft_mode_amplitude(s, 0.5, 1000, f, 1.0), 0.3, 1e-12);
  // Decay exp(-t): |y - 1| <= 0.02 from t = ln(50) on (envelope; the sample after).
  quell::Signal d{0.0, 1e-3, {}};
  for (int k = 0; k < 8000; ++k) d.values.push_back(1.0 - std::exp(-k * 1e-3));
  const auto ts = settling_time_s(d, 1.0, 1.0);
  ASSERT_TRUE(ts);
  EXPECT_NEAR(*ts, std::log(50.0), 1e-3);
  d.values.back() = 2.0;
  EXPECT_FALSE(settling_time_s(d, 1.0, 1.0));
  EXPECT_THAT([&] { fft_mode_amplitude(s, 5.5, 1000, f, 1.0); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("does not fit")));
}

TEST(RotaryTable, TableFiveFormAgreesWithTheAnalyticResidual) {
  const auto c = rotary_table_comparison({});
  ASSERT_TRUE(c) << c.error().reason;
  EXPECT_NEAR(c->mode.frequency_hz, 2.0, 1e-6);
  EXPECT_NEAR(c->mode.zeta, 0.08, 1e-6);
  EXPECT_NEAR(c->shifted_mode.frequency_hz, 1.5, 0.1);  // about 25 % lower
  ASSERT_EQ(c->rows.size(), 5u);
  EXPECT_DOUBLE_EQ(c->rows[0].vibration_pct, 100.0);
  // Each shaper leaves its analytic residual (DIGEST section 2) of the mode's vibration, since the
  // model is exact: 0 for zvd / negzv / negzvd, V = 5 % for negei.
  quell::shaping::ShaperSpec spec;
  spec.mode = {c->mode.frequency_hz, c->mode.zeta};
  for (std::size_t i = 1; i < c->rows.size(); ++i) {
    const auto fam = quell::shaping::parse_family(c->rows[i].shaper);
    const auto sh = quell::shaping::design(fam, spec);
    ASSERT_TRUE(sh);
    const double v = 100 * quell::shaping::residual_vibration(sh->sequence, spec.mode.frequency_hz,
                                                              spec.mode.zeta);
    EXPECT_NEAR(c->rows[i].vibration_pct, v, 0.3) << c->rows[i].shaper;
    ASSERT_TRUE(c->rows[i].settle_s) << c->rows[i].shaper;
    ASSERT_TRUE(c->rows[0].settle_s);
    EXPECT_LT(*c->rows[i].settle_s, *c->rows[0].settle_s) << c->rows[i].shaper;
    // With a 25 % lower frequency every shaper still beats the unshaped system.
    EXPECT_LT(c->rows[i].vibration_pct_shifted, c->rows[0].vibration_pct_shifted);
  }
}
