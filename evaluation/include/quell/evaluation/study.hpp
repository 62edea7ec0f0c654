#pragma once
/// The report's trajectory-following study (DIGEST §4, FIGS. 46-59) as one function:
/// a unit circle or square traced on the two-mode stage, unshaped or shaped per axis,
/// simulated, and scored against the desired shape.

#include <optional>
#include <string>
#include <vector>

#include "quell/core/signal.hpp"
#include "quell/dynamics/axis_model.hpp"
#include "quell/evaluation/contour.hpp"
#include "quell/geometry/path.hpp"
#include "quell/planner/timing.hpp"
#include "quell/shaping/apply.hpp"
#include "quell/shaping/design.hpp"

namespace quell::evaluation {

enum class StudyShape { kCircle, kSquare };
std::string_view to_string(StudyShape shape);
/// "circle" or "square"; throws std::invalid_argument otherwise.
StudyShape parse_study_shape(std::string_view name);

/// Which mode each axis's shaper is designed for.
enum class ShaperTarget {
  kPerAxis,  ///< each axis shaped for its own mode (x: f1, y: r f1)
  kLowMode,  ///< both axes shaped for the low mode f1
};

struct StudyCase {
  StudyShape shape = StudyShape::kCircle;
  double size_m = 1.0;               ///< circle radius or square side, m
  double departure_angle_rad = 0.0;  ///< initial direction relative to the low-mode (x) axis
  /// Low-mode vibration periods per traversal of the shape (FIG. 47: a 10 s circle at 1 Hz is
  /// 10 cycles/circle); sets the constant speed = length * f1 / cycles.
  double cycles_per_shape = 10.0;
  double f1_hz = 1.0;  ///< low mode (x axis), Hz
  double ratio = 1.0;  ///< r = f2 / f1 (y axis mode)
  double zeta = 0.05;  ///< damping of both modes
  dynamics::ModeForm form = dynamics::ModeForm::kSpringDamper;
  /// Timing: empty = the report's constant speed (velocity steps at start and end);
  /// otherwise profiled moves between corners under these limits (speed from cycles ignored).
  std::optional<planner::Profiled> profiled;
  std::optional<shaping::Family> shaper;  ///< empty: unshaped
  double vtol = 0.05;                     ///< EI families' vibration limit
  ShaperTarget target = ShaperTarget::kPerAxis;
  shaping::DelayAlignment alignment = shaping::DelayAlignment::kCentroid;
  double servo_rate_hz = 1000.0;
  /// Simulated time after the shaped command comes to rest, s; empty: 3 low-mode periods.
  std::optional<double> settle_s;

  /// A short label such as "circle r=1.5 zvd".
  [[nodiscard]] std::string label() const;
};

struct StudyResult {
  StudyCase study;
  geometry::Path desired;
  std::vector<shaping::ImpulseSequence> shapers;  ///< per axis, as applied (after alignment)
  std::string shaper_method;                      ///< "none", "closed-form" or "solver"
  Trajectory unshaped_command;
  Trajectory command;        ///< shaped (equals unshaped_command when unshaped)
  Trajectory response;       ///< simulated stage position
  double traversal_s = 0.0;  ///< time of the unshaped traversal
  double rest_s = 0.0;       ///< when the (shaped) command comes to rest
  /// Scored over the whole record (start at rest on the path to the end of settling); the
  /// record therefore includes start and stop transients.
  ContourStats contour;
  std::optional<CircleStats> circle;  ///< circles only, same window, nominal centre
  ResidualStats residual;             ///< after rest_s
};

/// Runs one case. Throws std::invalid_argument for bad parameters; returns no solution when
/// the shaper cannot be designed for an axis.
Expected<StudyResult> run_study_case(const StudyCase& study);

/// The embedded default of `quell demo`: unit circle and unit square, f1 = 1 Hz,
/// r in {1, 1.5}, zeta = 0.05, 10 cycles per shape, unshaped vs ZVD vs EI (V = 5%), per-axis
/// shapers aligned on their centroids, spring-damper modes, 1 kHz servo rate.
std::vector<StudyCase> demo_cases();

}  // namespace quell::evaluation
