#include "quell/dynamics/rotary_table.hpp"

#include <algorithm>
#include <cmath>

#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"
#include "quell/dynamics/vibration.hpp"
#include "quell/profiles/profile.hpp"
#include "quell/shaping/apply.hpp"
#include "quell/shaping/design.hpp"

namespace quell::dynamics {

namespace {

LoopSettings table_loop(const RotaryTableSetup& s) {
  const double wc = rad_per_s(s.loop_frequency_hz);
  LoopSettings loop;
  loop.servo_rate_hz = s.servo_rate_hz;
  loop.gains = {s.table_inertia * wc * wc, 0.0, 2.0 * 0.7 * s.table_inertia * wc};
  loop.feedback_output = "x1_m";
  return loop;
}

// The least-damped oscillatory closed-loop mode (the payload mode).
ModalPole payload_mode(const StateSpace& plant, const LoopSettings& loop) {
  const ClosedLoop cl = ClosedLoop::create(plant, loop).value();
  const auto poles = modal_poles(cl.closed_loop_poles(), cl.dt_s());
  ModalPole best;
  best.zeta = 2.0;
  for (const ModalPole& p : poles)
    if (p.s.imag() > 1e-9 && p.zeta < best.zeta) best = p;
  return best;
}

StateSpace chain(const RotaryTableSetup& s, double k, double c, double scale) {
  return n_mass_chain({{s.table_inertia, s.payload_inertia * scale}, {k}, {c}});
}

}  // namespace

void RotaryTableSetup::validate(const char* where) const {
  require_positive(where, "mode_frequency_hz", mode_frequency_hz, "Hz");
  require_in_range(where, "mode_zeta", mode_zeta, 0.0, false, 1.0, false);
  require_positive(where, "table_inertia", table_inertia, "kg m^2");
  require_positive(where, "payload_inertia", payload_inertia, "kg m^2");
  require_positive(where, "servo_rate_hz", servo_rate_hz, "Hz");
  require_positive(where, "loop_frequency_hz", loop_frequency_hz, "Hz");
  require_positive(where, "move_rad", move_rad, "rad");
  require_positive(where, "v_max_rad_s", v_max_rad_s, "rad/s");
  require_positive(where, "a_max_rad_s2", a_max_rad_s2, "rad/s^2");
  require_in_range(where, "frequency_shift", frequency_shift, 0.0, false, 2.0, true);
  require_positive(where, "record_s", record_s, "s");
  require_count_at_least(where, "fft_samples", fft_samples, 16);
  require_positive(where, "peak", peak);
  require_in_range(where, "vtol", vtol, 0.0, false, 1.0, false);
}

RotaryTable rotary_table(const RotaryTableSetup& setup, double payload_scale) {
  constexpr const char* kWhere = "dynamics::rotary_table";
  setup.validate(kWhere);
  require_positive(kWhere, "payload_scale", payload_scale);
  RotaryTable t;
  t.loop = table_loop(setup);
  // Start from the payload on a fixed table, then correct k and c on the closed-loop mode.
  const double w = rad_per_s(setup.mode_frequency_hz);
  double k = setup.payload_inertia * w * w;
  double c = 2.0 * setup.mode_zeta * std::sqrt(k * setup.payload_inertia);
  for (int it = 0; it < 60; ++it) {
    const ModalPole m = payload_mode(chain(setup, k, c, 1.0), t.loop);
    const double fr = setup.mode_frequency_hz / m.frequency_hz, zr = setup.mode_zeta / m.zeta;
    if (std::abs(fr - 1.0) < 1e-13 && std::abs(zr - 1.0) < 1e-13) break;
    k *= fr * fr;
    c *= zr * fr;
  }
  t.spring = k;
  t.damper = c;
  t.plant = chain(setup, k, c, payload_scale);
  t.mode = payload_mode(t.plant, t.loop);
  return t;
}

Expected<RotaryComparison> rotary_table_comparison(const RotaryTableSetup& setup) {
  constexpr const char* kWhere = "dynamics::rotary_table_comparison";
  setup.validate(kWhere);
  const RotaryTable orig = rotary_table(setup, 1.0);
  const RotaryTable heavy =
      rotary_table(setup, 1.0 / (setup.frequency_shift * setup.frequency_shift));
  if (std::abs(orig.mode.frequency_hz - setup.mode_frequency_hz) > 1e-6 ||
      std::abs(orig.mode.zeta - setup.mode_zeta) > 1e-6)
    return no_solution(
        "the table model could not be tuned to " + format_number(setup.mode_frequency_hz) +
        " Hz, zeta " + format_number(setup.mode_zeta) + " (reached " +
        format_number(orig.mode.frequency_hz) + " Hz, zeta " + format_number(orig.mode.zeta) + ")");
  RotaryComparison out;
  out.setup = setup;
  out.spring_n_m_per_rad = orig.spring;
  out.damper_n_m_s_per_rad = orig.damper;
  out.gains = orig.loop.gains;
  out.mode = orig.mode;
  out.shifted_mode = heavy.mode;

  // Shapers for the identified mode (undamped natural frequency |s| / 2 pi, damping zeta).
  shaping::ShaperSpec spec;
  spec.mode = {orig.mode.frequency_hz, orig.mode.zeta};
  spec.peak = setup.peak;
  spec.vtol = setup.vtol;
  struct Case {
    std::string name;
    shaping::ImpulseSequence seq;
  };
  std::vector<Case> cases{{"none", shaping::ImpulseSequence()}};
  for (shaping::Family f : {shaping::Family::kZvd, shaping::Family::kNegZv,
                            shaping::Family::kNegZvd, shaping::Family::kNegEi}) {
    auto s = shaping::design(f, spec);
    if (!s) return no_solution(std::string(shaping::to_string(f)) + ": " + s.error().reason);
    cases.push_back({std::string(shaping::to_string(f)), s->sequence});
  }

  const auto profile =
      profiles::MoveProfile::trapezoidal(setup.move_rad, setup.v_max_rad_s, setup.a_max_rad_s2);
  const double dt = 1.0 / setup.servo_rate_hz;
  const auto samples = static_cast<std::size_t>(std::llround(setup.record_s / dt)) + 1;
  Signal command{0.0, dt, std::vector<double>(samples)};
  for (std::size_t k = 0; k < samples; ++k)
    command.values[k] = profile.at(static_cast<double>(k) * dt).position_m;
  double longest = 0.0;
  for (const Case& c : cases) longest = std::max(longest, c.seq.last_time_s());
  out.window_start_s = profile.duration_s();
  if (profile.duration_s() + longest + static_cast<double>(setup.fft_samples) * dt > setup.record_s)
    fail_input(kWhere, "record_s = " + format_number(setup.record_s) +
                           " s is too short for the FFT window after the longest shaped move");

  auto run = [&](const RotaryTable& t, const shaping::ImpulseSequence& seq) {
    Signal shaped = shaping::apply(seq, command);
    shaped.values.resize(samples);  // same record for every case (already at rest)
    const ClosedLoop cl = ClosedLoop::create(t.plant, t.loop).value();
    const LoopResponse r = cl.simulate(shaped.values);
    return Signal{0.0, dt, r.outputs[t.plant.output_index("x2_m")]};
  };
  double base = 0.0;
  for (const Case& c : cases) {
    RotaryRow row;
    row.shaper = c.name;
    row.length_s = c.seq.duration_s();
    const Signal y = run(orig, c.seq), yh = run(heavy, c.seq);
    // Each run's window starts where its own command comes to rest (move + shaper length), so
    // the ratio to the unshaped run is the report's V (DIGEST section 2); the FFT is read at
    // the ringing (damped) frequency of the mode.
    const double start = profile.duration_s() + c.seq.last_time_s();
    const double a = fft_mode_amplitude(y, start, setup.fft_samples, orig.mode.s.imag() / kTwoPi,
                                        setup.move_rad);
    const double ah = fft_mode_amplitude(yh, start, setup.fft_samples, heavy.mode.s.imag() / kTwoPi,
                                         setup.move_rad);
    if (c.name == "none") base = a;
    row.vibration_pct = 100.0 * a / base;
    row.vibration_pct_shifted = 100.0 * ah / base;
    row.settle_s = settling_time_s(y, setup.move_rad, setup.move_rad);
    row.settle_s_shifted = settling_time_s(yh, setup.move_rad, setup.move_rad);
    out.rows.push_back(row);
  }
  return out;
}

}  // namespace quell::dynamics
