// Example: shape a trapezoidal move for a 2 Hz, 5%-damped axis with ZVD and EI, simulate it,
// and compare the vibration left after the move with the unshaped move.
//
// Build and run: cmake --build --preset release --target example_shape_a_move &&
//                ./build/release/examples/example_shape_a_move

#include <cmath>
#include <cstdio>
#include <vector>

#include "quell/dynamics/simulate.hpp"
#include "quell/profiles/profile.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/apply.hpp"
#include "quell/shaping/design.hpp"

int main() {
  using namespace quell;
  const double f = 2.0, zeta = 0.05, dt = 1e-3;  // Hz, -, s

  // 1. A 0.1 m trapezoidal move (v_max 0.25 m/s, a_max 2 m/s^2), sampled at 1 kHz.
  const auto move = profiles::MoveProfile::trapezoidal(0.1, 0.25, 2.0);
  Signal command{0.0, dt, {}};
  for (double t = 0.0; t < move.duration_s() + 3.0; t += dt)
    command.values.push_back(move.at(t).position_m);

  // 2. The axis: one mode at 2 Hz.
  const dynamics::AxisModel axis{{{f, zeta, 1.0}}, dynamics::ModeForm::kSpringDamper};

  // 3. Vibration left after the move, unshaped and shaped.
  auto residual = [&](const Signal& u) {
    dynamics::AxisSimulator sim(axis, dt);
    sim.reset(u.values.front());
    for (std::size_t k = 1; k < u.size(); ++k) sim.step(u.values[k]);
    return sim.modal_amplitudes_m(u.values.back())[0];
  };
  const double unshaped = residual(command);
  std::printf("move %.3f s, unshaped residual %.3f mm\n", move.duration_s(), unshaped * 1e3);
  bool ok = unshaped > 1e-4;
  for (auto family : {shaping::Family::kZvd, shaping::Family::kEi}) {
    shaping::ShaperSpec spec;
    spec.mode = {f, zeta};
    spec.vtol = 0.05;
    const auto shaper = shaping::design(family, spec);
    if (!shaper) return 1;
    Signal shaped = shaping::apply(shaper->sequence, command);
    shaped.values.resize(command.size() + 1000, shaped.values.back());
    Signal longer = command;
    longer.values.resize(shaped.size(), command.values.back());
    // Compare at the same instant: the ratio is what shaping::residual_vibration predicts
    // (times exp(zeta w t_n), since V is referred to the last impulse).
    const double ratio = residual(shaped) / residual(longer);
    const double predicted =
        shaping::residual_vibration(shaper->sequence, f, zeta) *
        std::exp(zeta * 2 * 3.141592653589793 * f * shaper->sequence.last_time_s());
    std::printf("%-4s (%s, %.3f s): residual %.5f of unshaped, predicted %.5f\n",
                std::string(shaping::to_string(family)).c_str(),
                std::string(shaping::to_string(shaper->method)).c_str(),
                shaper->sequence.duration_s(), ratio, predicted);
    ok = ok && std::abs(ratio - predicted) < 1e-3;
  }
  return ok ? 0 : 1;
}
