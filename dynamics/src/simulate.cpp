#include "quell/dynamics/simulate.hpp"

#include <cmath>
#include <string>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"

namespace quell::dynamics {

AxisSimulator::AxisSimulator(const AxisModel& model, double dt_s) {
  constexpr const char* kWhere = "dynamics::AxisSimulator";
  model.validate(kWhere);
  require_positive(kWhere, "dt_s", dt_s, "s");
  for (const AxisMode& am : model.modes) {
    Mode m;
    m.w = rad_per_s(am.frequency_hz);
    m.zeta = am.zeta;
    m.weight = am.participation;
    const double a0 = m.w * m.w, a1 = 2 * m.zeta * m.w;
    m.c1 = a0;
    m.c2 = model.form == ModeForm::kSpringDamper ? a1 : 0.0;
    // Augmented system [x; u; du/dt] with du/dt constant over the step (first-order hold).
    Eigen::Matrix4d aug = Eigen::Matrix4d::Zero();
    aug(0, 1) = 1.0;
    aug(1, 0) = -a0;
    aug(1, 1) = -a1;
    aug(1, 2) = 1.0;
    aug(2, 3) = 1.0;
    const Eigen::Matrix4d e = (aug * dt_s).exp();
    m.p11 = e(0, 0);
    m.p12 = e(0, 1);
    m.p21 = e(1, 0);
    m.p22 = e(1, 1);
    m.g1 = e(0, 2);
    m.g2 = e(1, 2);
    m.h1 = e(0, 3) / dt_s;
    m.h2 = e(1, 3) / dt_s;  // multiplies the increment du over the step
    modes_.push_back(m);
  }
  reset(0.0);
}

void AxisSimulator::reset(double position_m) {
  require_finite("dynamics::AxisSimulator::reset", "position_m", position_m, "m");
  u_ = position_m;
  for (Mode& m : modes_) {
    m.x1 = position_m / (m.w * m.w);
    m.x2 = 0.0;
  }
}

double AxisSimulator::step(double command_next_m) {
  const double du = command_next_m - u_;
  for (Mode& m : modes_) {
    const double x1 = m.p11 * m.x1 + m.p12 * m.x2 + m.g1 * u_ + m.h1 * du;
    const double x2 = m.p21 * m.x1 + m.p22 * m.x2 + m.g2 * u_ + m.h2 * du;
    m.x1 = x1;
    m.x2 = x2;
  }
  u_ = command_next_m;
  return position_m();
}

double AxisSimulator::position_m() const {
  if (modes_.empty()) return u_;
  double y = 0.0;
  for (const Mode& m : modes_) y += m.weight * (m.c1 * m.x1 + m.c2 * m.x2);
  return y;
}

double AxisSimulator::velocity_m_s() const {
  double v = 0.0;
  for (const Mode& m : modes_) {
    const double x2dot = -m.w * m.w * m.x1 - 2 * m.zeta * m.w * m.x2 + u_;
    v += m.weight * (m.c1 * m.x2 + m.c2 * x2dot);
  }
  return v;
}

std::vector<double> AxisSimulator::modal_amplitudes_m(double settle_m) const {
  std::vector<double> out;
  out.reserve(modes_.size());
  for (const Mode& m : modes_) {
    // Deviation from the settled state under the constant command settle_m.
    const double x2dot = -m.w * m.w * m.x1 - 2 * m.zeta * m.w * m.x2 + settle_m;
    const double e = m.c1 * m.x1 + m.c2 * m.x2 - settle_m;
    const double edot = m.c1 * m.x2 + m.c2 * x2dot;
    const double wd = m.w * std::sqrt(1.0 - m.zeta * m.zeta);
    out.push_back(std::abs(m.weight) * std::hypot(e, (edot + m.zeta * m.w * e) / wd));
  }
  return out;
}

Signal simulate(const AxisModel& model, const Signal& command) {
  command.validate("dynamics::simulate", "command");
  AxisSimulator sim(model, command.dt_s);
  sim.reset(command.values.front());
  Signal out{command.t0_s, command.dt_s, std::vector<double>(command.size())};
  out.values[0] = sim.position_m();
  for (std::size_t k = 1; k < command.size(); ++k) out.values[k] = sim.step(command.values[k]);
  return out;
}

Trajectory simulate(const MachineModel& model, const Trajectory& command) {
  command.validate("dynamics::simulate", "command");
  if (model.axes.size() != command.axis_count())
    fail_input("dynamics::simulate", "model has " + std::to_string(model.axes.size()) +
                                         " axes but the command has " +
                                         std::to_string(command.axis_count()));
  Trajectory out{command.t0_s, command.dt_s, {}};
  for (std::size_t a = 0; a < command.axis_count(); ++a)
    out.axes.push_back(simulate(model.axes[a], command.axis(a)).values);
  return out;
}

}  // namespace quell::dynamics
