#include <cmath>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "quell/core/units.hpp"
#include "quell/dynamics/simulate.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/apply.hpp"
#include "quell/shaping/closed_form.hpp"

using namespace quell;
using namespace quell::dynamics;
using ::testing::HasSubstr;

namespace {

// Analytic unit-step responses of one mode (w, zeta), t >= 0.
double step_spring(double w, double z, double t) {  // w^2 / (s^2 + 2 z w s + w^2)
  const double wd = w * std::sqrt(1 - z * z);
  return 1 - std::exp(-z * w * t) * (std::cos(wd * t) + z * w / wd * std::sin(wd * t));
}
double impulse_spring(double w, double z, double t) {  // derivative of step_spring
  const double wd = w * std::sqrt(1 - z * z);
  return w * w / wd * std::exp(-z * w * t) * std::sin(wd * t);
}
double step_spring_damper(double w, double z, double t) {  // (2 z w s + w^2) / (...)
  return step_spring(w, z, t) + 2 * z / w * impulse_spring(w, z, t);
}

Signal step_command(double dt, std::size_t n) {
  Signal s{0.0, dt, std::vector<double>(n, 1.0)};
  s.values[0] = 0.0;
  return s;
}

// Free-vibration amplitude left by `command` on a one-mode axis, at the end of the record.
double residual_amplitude(const AxisModel& m, const Signal& command) {
  AxisSimulator sim(m, command.dt_s);
  sim.reset(command.values.front());
  for (std::size_t k = 1; k < command.size(); ++k) sim.step(command.values[k]);
  return sim.modal_amplitudes_m(command.values.back()).at(0);
}

}  // namespace

TEST(Simulate, RigidAxisIsTheIdentity) {
  Signal u{0.0, 0.01, {0.0, 0.5, 2.0, -1.0}};
  EXPECT_EQ(simulate(AxisModel{}, u).values, u.values);
}

TEST(Simulate, StepResponsesMatchTheAnalyticFormsAtAnyStepSize) {
  // The command ramps from 0 to 1 over the first sample (first-order hold), so compare with
  // the analytic response to that ramp: the step response averaged over one sample.
  for (ModeForm form : {ModeForm::kSpringDamper, ModeForm::kSpringOnly}) {
    for (double dt : {1e-3, 0.05}) {
      const double f = 1.3, z = 0.07, w = kTwoPi * f;
      AxisModel m{{{f, z, 1.0}}, form};
      const Signal y = simulate(m, step_command(dt, 400));
      auto step = [&](double t) {
        return form == ModeForm::kSpringOnly ? step_spring(w, z, t) : step_spring_damper(w, z, t);
      };
      for (std::size_t k = 2; k < y.size(); k += 37) {
        // Response to a unit ramp over [0, dt]: (1/dt) * integral of the step response over [t -
        // dt, t].
        const double t = y.time_s(k);
        double integral = 0;
        const int n = 2000;
        for (int i = 0; i < n; ++i) integral += step(t - dt + (i + 0.5) * dt / n) * dt / n;
        EXPECT_NEAR(y.values[k], integral / dt, 1e-7)
            << "form " << to_string(form) << " dt " << dt << " k " << k;
      }
    }
  }
}

TEST(Simulate, ShapedStepResidualMatchesAnalyticResidual) {
  // The cross-check: simulated residual vibration of a shaped step equals the
  // analytic residual (DIGEST §2) to 1e-6. Amplitudes are compared at the same instant,
  // so the analytic ratio is V * exp(zeta w t_n) (V is referred to the last impulse).
  const double dt = 1e-4;
  const unsigned seed = 5;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> fd(0.5, 3.0), zd(0.0, 0.2);
  for (int c = 0; c < 12; ++c) {
    const double f = fd(rng), z = zd(rng);
    SCOPED_TRACE("seed 5 case " + std::to_string(c));
    for (ModeForm form : {ModeForm::kSpringDamper, ModeForm::kSpringOnly}) {
      AxisModel m{{{f, z, 1.0}}, form};
      for (const shaping::ImpulseSequence& s :
           {shaping::zv(f * 1.07, z), shaping::zvd(f * 0.9, z), shaping::ei_undamped(f, 0.05),
            shaping::mzv(f * 1.2, z)}) {
        // Measure both just after the shaped command ends, before the vibration has decayed
        // into rounding (heavily damped modes lose 20 decades in a few seconds).
        const Signal step = step_command(dt, 100);
        Signal shaped = shaping::apply(s, step);
        const std::size_t n = shaped.size();
        const double unshaped = residual_amplitude(m, step_command(dt, n));
        const double sim = residual_amplitude(m, shaped) / unshaped;
        const double analytic =
            shaping::residual_vibration(s, f, z) * std::exp(z * kTwoPi * f * s.last_time_s());
        EXPECT_NEAR(sim, analytic, 1e-6);
      }
    }
  }
}

TEST(Simulate, FreeVibrationDecaysAtTheModalRate) {
  const double f = 2.0, z = 0.05, dt = 1e-3;
  AxisModel m{{{f, z, 1.0}}, ModeForm::kSpringDamper};
  AxisSimulator sim(m, dt);
  sim.reset(0.0);
  sim.step(1.0);
  const double a0 = sim.modal_amplitudes_m(1.0)[0];
  for (int k = 0; k < 1000; ++k) sim.step(1.0);
  const double a1 = sim.modal_amplitudes_m(1.0)[0];
  EXPECT_NEAR(a1 / a0, std::exp(-z * kTwoPi * f * 1000 * dt), 1e-9);
}

TEST(Simulate, MultiModeAxisIsTheWeightedSumOfItsModes) {
  const double dt = 2e-3;
  Signal u{0.0, dt, {}};
  for (int k = 0; k < 3000; ++k) u.values.push_back(std::sin(0.003 * k * k));
  AxisModel a{{{1.0, 0.02, 1.0}}, ModeForm::kSpringDamper};
  AxisModel b{{{3.7, 0.1, 1.0}}, ModeForm::kSpringDamper};
  AxisModel ab{{{1.0, 0.02, 0.3}, {3.7, 0.1, 0.7}}, ModeForm::kSpringDamper};
  const Signal ya = simulate(a, u), yb = simulate(b, u), yab = simulate(ab, u);
  for (std::size_t k = 0; k < u.size(); ++k)
    ASSERT_NEAR(yab.values[k], 0.3 * ya.values[k] + 0.7 * yb.values[k], 1e-12);
}

TEST(Simulate, RejectsBadModels) {
  AxisModel bad{{{1.0, 0.1, 0.5}, {2.0, 0.1, 0.4}}, ModeForm::kSpringDamper};
  try {
    AxisSimulator sim(bad, 1e-3);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("participations sum to 0.9"));
  }
  AxisModel neg{{{-1.0, 0.1, 1.0}}, ModeForm::kSpringDamper};
  EXPECT_THROW(AxisSimulator(neg, 1e-3), std::invalid_argument);
  EXPECT_THROW(AxisSimulator(AxisModel{}, 0.0), std::invalid_argument);
  MachineModel stage = two_mode_stage(1.0, 1.5, 0.05);
  Trajectory one_axis{0.0, 0.01, {{0.0, 1.0}}};
  EXPECT_THROW(simulate(stage, one_axis), std::invalid_argument);
  EXPECT_THROW(parse_mode_form("rigid"), std::invalid_argument);
}
