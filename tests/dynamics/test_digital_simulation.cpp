// Cross-check of digital shapers against simulation: a grid sequence shaping a step command on
// the controller's own sample period (dt = the shaper's grid) drives the exact-discretised mode;
// the simulated residual must equal the analytic residual of the grid sequence.

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "quell/core/units.hpp"
#include "quell/dynamics/simulate.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/apply.hpp"
#include "quell/shaping/digital.hpp"

using namespace quell;
using namespace quell::dynamics;

namespace {

// Free-vibration amplitude the command leaves on the mode, at the end of the record.
double residual_amplitude(const AxisModel& m, const Signal& command) {
  AxisSimulator sim(m, command.dt_s);
  sim.reset(command.values.front());
  for (std::size_t k = 1; k < command.size(); ++k) sim.step(command.values[k]);
  return sim.modal_amplitudes_m(command.values.back()).at(0);
}

Signal step_on_grid(double dt, std::size_t n) {
  Signal s{0.0, dt, std::vector<double>(n, 1.0)};
  s.values[0] = 0.0;
  return s;
}

}  // namespace

TEST(DigitalSimulation, GridShapersOnTheControllerSamplePeriod) {
  struct Case {
    double f, zeta, dt;
  };
  // The report's 2.88 Hz / 10 Hz case, the rotary table's modes at 250 Hz, and a damped one.
  for (const Case& c : {Case{2.88, 0.0, 0.1}, Case{2.34, 0.10, 0.004}, Case{3.90, 0.01, 0.004},
                        Case{1.7, 0.05, 0.05}}) {
    for (shaping::DigitalMethod method :
         {shaping::DigitalMethod::kNearest, shaping::DigitalMethod::kSplit,
          shaping::DigitalMethod::kExtrapolate, shaping::DigitalMethod::kExact,
          shaping::DigitalMethod::kMatrix}) {
      SCOPED_TRACE(std::to_string(c.f) + " Hz, " + std::string(shaping::to_string(method)));
      const shaping::Mode mode{c.f, c.zeta};
      shaping::ShaperSpec spec;
      spec.mode = mode;
      const auto d = shaping::design_digital(shaping::Family::kZvd, {mode},
                                             shaping::MultiMode::kConvolve, spec, c.dt, method);
      ASSERT_TRUE(d.has_value()) << d.error().reason;
      for (ModeForm form : {ModeForm::kSpringOnly, ModeForm::kSpringDamper}) {
        const AxisModel m{{{c.f, c.zeta, 1.0}}, form};
        const Signal shaped = shaping::apply(d->sequence, step_on_grid(c.dt, 3));
        const double sim = residual_amplitude(m, shaped) /
                           residual_amplitude(m, step_on_grid(c.dt, shaped.size()));
        // Compared at the same instant: the analytic ratio is V exp(zeta w t_n) (DIGEST §2).
        const double analytic = shaping::residual_vibration(d->sequence, c.f, c.zeta) *
                                std::exp(c.zeta * kTwoPi * c.f * d->sequence.last_time_s());
        EXPECT_NEAR(sim, analytic, 1e-9);
        if (method == shaping::DigitalMethod::kExact || method == shaping::DigitalMethod::kSplit ||
            method == shaping::DigitalMethod::kMatrix) {
          EXPECT_LT(sim, 1e-9);
        }
      }
    }
  }
}
