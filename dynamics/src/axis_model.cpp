#include "quell/dynamics/axis_model.hpp"

#include <cmath>
#include <string>

#include "quell/core/validate.hpp"

namespace quell::dynamics {

std::string_view to_string(ModeForm form) {
  return form == ModeForm::kSpringDamper ? "spring-damper" : "spring";
}

ModeForm parse_mode_form(std::string_view name) {
  if (name == "spring-damper") return ModeForm::kSpringDamper;
  if (name == "spring") return ModeForm::kSpringOnly;
  fail_input("dynamics::parse_mode_form",
             "form = '" + std::string(name) + "' is not one of spring-damper, spring");
}

void AxisModel::validate(std::string_view where) const {
  double sum = 0.0;
  for (std::size_t i = 0; i < modes.size(); ++i) {
    const std::string n = "modes[" + std::to_string(i) + "]";
    require_positive(where, n + ".frequency_hz", modes[i].frequency_hz, "Hz");
    require_damping(where, n + ".zeta", modes[i].zeta);
    require_finite(where, n + ".participation", modes[i].participation);
    sum += modes[i].participation;
  }
  if (!modes.empty() && std::abs(sum - 1.0) > 1e-9)
    fail_input(where, "participations sum to " + format_number(sum) +
                          "; they must sum to 1 so the axis tracks a constant command");
}

MachineModel two_mode_stage(double f1_hz, double ratio, double zeta, ModeForm form) {
  constexpr const char* kWhere = "dynamics::two_mode_stage";
  require_positive(kWhere, "f1_hz", f1_hz, "Hz");
  require_positive(kWhere, "ratio", ratio);
  require_damping(kWhere, "zeta", zeta);
  MachineModel m;
  m.axes.push_back(AxisModel{{{f1_hz, zeta, 1.0}}, form});
  m.axes.push_back(AxisModel{{{ratio * f1_hz, zeta, 1.0}}, form});
  return m;
}

}  // namespace quell::dynamics
