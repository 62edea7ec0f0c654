#include "quell/dynamics/two_mass.hpp"

#include <cmath>
#include <string>

#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"

namespace quell::dynamics {

namespace {

// Modal coordinates: centre of mass (x_c, v_c) and stretch (q = x1 - x2, qd).
struct Modal {
  double xc, vc, q, qd;
};

Modal to_modal(const TwoMassModel& m, const TwoMassState& s) {
  const double mt = m.total_mass_kg();
  return {(m.m1_kg * s.x1_m + m.m2_kg * s.x2_m) / mt,
          (m.m1_kg * s.v1_m_s + m.m2_kg * s.v2_m_s) / mt, s.x1_m - s.x2_m, s.v1_m_s - s.v2_m_s};
}

TwoMassState from_modal(const TwoMassModel& m, const Modal& c) {
  const double mt = m.total_mass_kg();
  const double f1 = m.m2_kg / mt, f2 = m.m1_kg / mt;
  return {c.xc + f1 * c.q, c.vc + f1 * c.qd, c.xc - f2 * c.q, c.vc - f2 * c.qd};
}

}  // namespace

void TwoMassModel::validate(const char* where) const {
  require_positive(where, "m1_kg", m1_kg, "kg");
  require_positive(where, "m2_kg", m2_kg, "kg");
  require_positive(where, "k_n_per_m", k_n_per_m, "N/m");
}

double TwoMassModel::flexible_omega_rad_s() const {
  return std::sqrt(k_n_per_m * total_mass_kg() / (m1_kg * m2_kg));
}

double TwoMassModel::flexible_frequency_hz() const {
  return flexible_omega_rad_s() / kTwoPi;
}

double TwoMassModel::step_vibration_m(double force_n) const {
  const double w = flexible_omega_rad_s();
  return std::abs(force_n) / (m1_kg * w * w);
}

TwoMassState advance(const TwoMassModel& model, const TwoMassState& state, double force_n,
                     double duration_s) {
  const double w = model.flexible_omega_rad_s(), t = duration_s;
  Modal c = to_modal(model, state);
  const double a = force_n / model.total_mass_kg();
  c.xc += c.vc * t + 0.5 * a * t * t;
  c.vc += a * t;
  const double q_static = force_n / (model.m1_kg * w * w);
  const double e = c.q - q_static, cs = std::cos(w * t), sn = std::sin(w * t);
  c.q = q_static + e * cs + c.qd / w * sn;
  c.qd = -e * w * sn + c.qd * cs;
  return from_modal(model, c);
}

double stretch_amplitude_m(const TwoMassModel& model, const TwoMassState& state, double force_n) {
  const double w = model.flexible_omega_rad_s();
  const Modal c = to_modal(model, state);
  return std::hypot(c.q - force_n / (model.m1_kg * w * w), c.qd / w);
}

void ForceHistory::validate(const char* where) const {
  for (std::size_t i = 0; i < switches.size(); ++i) {
    const std::string n = "switches[" + std::to_string(i) + "]";
    require_non_negative(where, n + ".time_s", switches[i].time_s, "s");
    require_finite(where, n + ".force_n", switches[i].force_n, "N");
    if (i > 0 && switches[i].time_s < switches[i - 1].time_s)
      fail_input(where, n + ".time_s = " + format_number(switches[i].time_s) +
                            " s must be >= the previous switch time " +
                            format_number(switches[i - 1].time_s) + " s");
  }
}

double ForceHistory::at(double t_s) const {
  double f = 0.0;
  for (const ForceSwitch& s : switches) {
    if (s.time_s > t_s) break;
    f = s.force_n;
  }
  return f;
}

TwoMassState simulate_to(const TwoMassModel& model, const ForceHistory& force, double t_end_s,
                         const TwoMassState& initial) {
  constexpr const char* kWhere = "dynamics::simulate_to";
  model.validate(kWhere);
  force.validate(kWhere);
  require_non_negative(kWhere, "t_end_s", t_end_s, "s");
  TwoMassState s = initial;
  double t = 0.0, f = 0.0;
  for (const ForceSwitch& sw : force.switches) {
    if (sw.time_s >= t_end_s) break;
    s = advance(model, s, f, sw.time_s - t);
    t = sw.time_s;
    f = sw.force_n;
  }
  return advance(model, s, f, t_end_s - t);
}

TwoMassResponse simulate_two_mass(const TwoMassModel& model, const ForceHistory& force,
                                  double t_end_s, double dt_s, const TwoMassState& initial) {
  constexpr const char* kWhere = "dynamics::simulate_two_mass";
  model.validate(kWhere);
  force.validate(kWhere);
  require_non_negative(kWhere, "t_end_s", t_end_s, "s");
  require_positive(kWhere, "dt_s", dt_s, "s");
  const double steps = std::ceil(t_end_s / dt_s - 1e-9);
  if (steps > 1e7)
    fail_input(kWhere, "t_end_s / dt_s = " + format_number(t_end_s / dt_s) +
                           " samples; at most 1e7 are allowed");
  const auto count = static_cast<std::size_t>(steps) + 1;
  TwoMassResponse r;
  for (auto* v : {&r.t_s, &r.force_n, &r.x1_m, &r.x2_m, &r.v1_m_s, &r.v2_m_s}) v->reserve(count);
  // The state at each switch, then each sample from the last switch before it.
  TwoMassState at_switch = initial;
  double t_switch = 0.0, f = 0.0;
  std::size_t next = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const double t = k + 1 == count ? t_end_s : static_cast<double>(k) * dt_s;
    while (next < force.switches.size() && force.switches[next].time_s <= t) {
      at_switch = advance(model, at_switch, f, force.switches[next].time_s - t_switch);
      t_switch = force.switches[next].time_s;
      f = force.switches[next].force_n;
      ++next;
    }
    const TwoMassState s = advance(model, at_switch, f, t - t_switch);
    r.t_s.push_back(t);
    r.force_n.push_back(f);
    r.x1_m.push_back(s.x1_m);
    r.x2_m.push_back(s.x2_m);
    r.v1_m_s.push_back(s.v1_m_s);
    r.v2_m_s.push_back(s.v2_m_s);
  }
  return r;
}

}  // namespace quell::dynamics
