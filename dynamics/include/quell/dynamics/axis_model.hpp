#pragma once
/// Flexible machine axes: the report's FIG. 46 model and its simulation.
///
/// Each axis is a sum of modes tracking its position command. A mode with undamped
/// natural frequency f (w = 2 pi f) and damping zeta responds to the command u as
///   kSpringDamper (default, DIGEST §4): (2 zeta w s + w^2) / (s^2 + 2 zeta w s + w^2)
///     the controller's and structure's spring and damper both act on (command - position);
///   kSpringOnly: w^2 / (s^2 + 2 zeta w s + w^2).
/// An axis with no modes is rigid: its position equals the command.

#include <string_view>
#include <vector>

#include "quell/core/signal.hpp"

namespace quell::dynamics {

enum class ModeForm { kSpringDamper, kSpringOnly };
std::string_view to_string(ModeForm form);
/// Parses "spring-damper" or "spring"; throws std::invalid_argument otherwise.
ModeForm parse_mode_form(std::string_view name);

struct AxisMode {
  double frequency_hz = 1.0;   ///< undamped natural frequency, Hz (> 0)
  double zeta = 0.0;           ///< damping ratio, [0, 1)
  double participation = 1.0;  ///< share of the axis response; an axis's shares sum to 1
};

struct AxisModel {
  std::vector<AxisMode> modes;  ///< empty: rigid axis
  ModeForm form = ModeForm::kSpringDamper;

  /// Throws std::invalid_argument naming the mode and rule (frequency > 0, 0 <= zeta < 1,
  /// participation finite, participations summing to 1 within 1e-9 so a constant command is
  /// tracked exactly).
  void validate(std::string_view where) const;
};

/// An XY (or XYZ) machine: one AxisModel per command axis, in axis order.
struct MachineModel {
  std::vector<AxisModel> axes;
};

/// The report's two-mode stage (FIG. 46): x has one mode at f1, y one at ratio * f1,
/// both with damping zeta (DIGEST §4: f1 = 1 Hz, r in {1, 1.5}, zeta in {0, 0.05}).
MachineModel two_mode_stage(double f1_hz, double ratio, double zeta,
                            ModeForm form = ModeForm::kSpringDamper);

}  // namespace quell::dynamics
