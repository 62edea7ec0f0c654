#pragma once
/// The report's trajectory-following study (DIGEST §4, FIGS. 46-59) as one function:
/// a circle, square or raster scan traced on a flexible XY machine (by default the report's
/// two-mode stage), unshaped or shaped per axis, simulated, and scored against the desired shape.
///
/// Conventions (stated with every result by the report writers):
/// - Frequency error: `true_over_model` = f_true / f_model. The shapers (and the speed from
///   cycles_per_shape, and the radius compensation) use the MODEL; the simulated plant has every
///   mode frequency of the model multiplied by true_over_model (damping unchanged). 1.2 is the
///   machine 20 % stiffer than modelled; FIGS. 51 / 57 plot against this ratio.
/// - Lead-in (the transient allowance of FIG. 58, circles only): the command runs
///   lead_in_periods low-mode periods of the same circle, at the same speed, before the measured
///   revolution and as long after it; the measured window is the one revolution of the
///   reference delayed by the shaper's centroid, so the start and stop transients fall outside.
/// - Larger radius (FIG. 58, circles only): each axis's command radius is divided by its
///   shaper's gain |S(i w_c)| at the circle's frequency w_c = v / R (kShaper, the issue's
///   definition) or by |S(i w_c)| |H_model(i w_c)| (kShaperAndStage, also undoing the modelled
///   stage's gain).

#include <array>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "quell/core/signal.hpp"
#include "quell/dynamics/axis_model.hpp"
#include "quell/evaluation/contour.hpp"
#include "quell/geometry/path.hpp"
#include "quell/planner/timing.hpp"
#include "quell/shaping/apply.hpp"
#include "quell/shaping/design.hpp"

namespace quell::evaluation {

enum class StudyShape { kCircle, kSquare, kScan };
std::string_view to_string(StudyShape shape);
/// "circle", "square" or "scan"; throws std::invalid_argument otherwise.
StudyShape parse_study_shape(std::string_view name);

/// Which mode each axis's shaper is designed for.
enum class ShaperTarget {
  kPerAxis,  ///< each axis shaped for its own modes (two-mode stage: x f1, y r f1)
  kLowMode,  ///< every axis shaped for the lowest mode of the model
};
/// "per-axis" or "low-mode".
std::string_view to_string(ShaperTarget target);
ShaperTarget parse_shaper_target(std::string_view name);

/// The "larger radius" of FIG. 58 (circles only).
enum class RadiusCompensation {
  kNone,
  kShaper,          ///< command radius / |S(i w_c)| per axis
  kShaperAndStage,  ///< command radius / (|S(i w_c)| |H_model(i w_c)|) per axis
};
/// "none", "shaper" or "shaper+stage".
std::string_view to_string(RadiusCompensation compensation);
RadiusCompensation parse_radius_compensation(std::string_view name);

/// "ccw" or "cw".
std::string_view to_string(geometry::Direction direction);
geometry::Direction parse_direction(std::string_view name);

/// The raster of a scan study (geometry::raster): lines of length StudyCase::size_m along the
/// departure angle, `pitch_m` apart, covering `height_m`.
struct ScanPattern {
  double height_m = 0.5;
  double pitch_m = 0.1;
};

struct StudyCase {
  StudyShape shape = StudyShape::kCircle;
  double size_m = 1.0;               ///< circle radius, square side or scan line length, m
  double departure_angle_rad = 0.0;  ///< initial direction relative to the low-mode (x) axis
  geometry::Direction direction = geometry::Direction::kCounterClockwise;  ///< circle, square
  /// Low-mode vibration periods per traversal of the shape (FIG. 47: a 10 s circle at 1 Hz is
  /// 10 cycles/circle; scans: per scan line); sets the constant speed
  /// = length * f_ref / cycles, f_ref = reference_frequency_hz().
  double cycles_per_shape = 10.0;
  double f1_hz = 1.0;  ///< low mode (x axis) of the two-mode stage, Hz
  double ratio = 1.0;  ///< r = f2 / f1 (y axis mode)
  double zeta = 0.05;  ///< damping of both modes
  dynamics::ModeForm form = dynamics::ModeForm::kSpringDamper;
  /// The machine the shapers are designed for, instead of the two-mode stage (then f1_hz,
  /// ratio, zeta and form are unused): one AxisModel per axis, exactly 2 axes.
  std::optional<dynamics::MachineModel> model;
  /// Frequency error f_true / f_model (> 0): the plant's mode frequencies are the model's
  /// times this.
  double true_over_model = 1.0;
  /// The simulated machine when it differs from the model in more than its frequencies (for
  /// example a rigid stage: axes without modes); true_over_model still scales its modes.
  std::optional<dynamics::MachineModel> plant;
  /// Timing: empty = the report's constant speed (velocity steps at start and end and at every
  /// corner); otherwise profiled moves between corners under these limits (speed from cycles
  /// ignored).
  std::optional<planner::Profiled> profiled;
  /// Profiled moves between corners whose limits follow from the cycles: v_max = the constant
  /// speed, a_max = v_max f_ref / accel_periods (full speed in accel_periods low-mode periods),
  /// jerk = 4 a_max f_ref / accel_periods (jerk phases a quarter of that). Excludes `profiled`.
  std::optional<profiles::ProfileKind> profile;
  double accel_periods = 0.5;
  std::optional<shaping::Family> shaper;  ///< empty: unshaped
  double vtol = 0.05;                     ///< EI families' vibration limit
  ShaperTarget target = ShaperTarget::kPerAxis;
  shaping::DelayAlignment alignment = shaping::DelayAlignment::kCentroid;
  RadiusCompensation compensation = RadiusCompensation::kNone;  ///< circles only
  double lead_in_periods = 0.0;  ///< circles only: transient allowance (>= 0; 0 = none)
  ScanPattern scan;
  double servo_rate_hz = 1000.0;
  /// Simulated time after the shaped command comes to rest, s; empty: 3 low-mode periods.
  std::optional<double> settle_s;

  /// A short label such as "circle r=1.5 zvd"; parameters away from their defaults are added
  /// ("circle r=1.5 zvd true/model=1.2 comp=shaper lead=2").
  [[nodiscard]] std::string label() const;
  /// The model the shapers are designed for (`model` or the two-mode stage).
  [[nodiscard]] dynamics::MachineModel model_machine() const;
  /// The simulated machine (`plant` or the model) with every mode frequency times
  /// true_over_model.
  [[nodiscard]] dynamics::MachineModel plant_machine() const;
  /// The frequency that cycles_per_shape counts periods of: f1_hz, or the lowest mode of
  /// `model`. Throws std::invalid_argument if `model` has no mode.
  [[nodiscard]] double reference_frequency_hz() const;
};

/// Corner-by-corner contour error of a square: every sample is charged to the corner nearest
/// its closest point along the path (within half a side).
struct SquareStats {
  /// Max contour error per corner, m: [0] the start/end corner, then in path order.
  std::array<double, 4> corner_peak_m{};
};

/// Vibration while scanning: contour error of the samples whose closest point lies on a scan
/// line (not a step-over), which for a straight line is the deviation across it.
struct ScanStats {
  std::vector<double> line_max_m;  ///< per scan line, in scan order
  std::vector<double> line_rms_m;
  double max_m = 0.0;  ///< over every scan-line sample
  double rms_m = 0.0;
  double step_max_m = 0.0;  ///< over the samples nearest a step-over
};

/// Tracking error (FIG. 59): |response(t) - reference(t - delay_s)|, the reference being the
/// planned (uncompensated, unshaped) command and delay_s the largest centroid of the applied
/// shapers (the mean delay shaping adds), over the scored window.
struct TrackingStats {
  double delay_s = 0.0;
  double max_m = 0.0;
  double rms_m = 0.0;
};

/// The mean square contour error of a case split by cause, over the scored window (samples k):
/// what the shaped command itself does to the shape, and what the machine's vibration adds.
/// By the triangle inequality sqrt(contour_ms) <= sqrt(shaping_ms) + sqrt(vibration_ms).
struct ErrorSplit {
  /// mean_k d(command_k, shape)^2, m^2: the contour error a rigid stage following the shaped
  /// (and compensated, if asked) command would have: corner rounding, the radius shrink.
  /// 0 up to rounding when unshaped.
  double shaping_ms_m2 = 0.0;
  /// mean_k |response_k - command_k|^2, m^2: the residual-vibration part (the stage's lag and
  /// ringing about the command it was given).
  double vibration_ms_m2 = 0.0;
  /// mean_k d(response_k, shape)^2 = contour.rms_m^2, m^2.
  double contour_ms_m2 = 0.0;
};

/// Every score of a case (what a sweep keeps).
struct StudyScores {
  std::string shaper_method = "none";  ///< "none", "closed-form" or "solver"
  double traversal_s = 0.0;  ///< time of the unshaped traversal (with lead-in and lead-out)
  double rest_s = 0.0;       ///< when the (shaped) command comes to rest
  /// The scored samples: the whole record (start at rest on the path to the end of settling)
  /// or, with a lead-in, the measured revolution.
  Window window;
  double speed_m_s = 0.0;  ///< constant speed (0 with profiled timing)
  /// Per-axis factor the command's radius was multiplied by (1 without compensation).
  std::array<double, 2> command_scale{1.0, 1.0};
  ContourStats contour;
  std::optional<CircleStats> circle;  ///< circles: same window, nominal centre and radius
  std::optional<SquareStats> square;
  std::optional<ScanStats> scan;
  TrackingStats tracking;
  ErrorSplit split;        ///< mean square contour error: shaping part, vibration part
  ResidualStats residual;  ///< after rest_s
};

struct StudyResult : StudyScores {
  StudyCase study;
  geometry::Path desired;    ///< the shape scored against
  geometry::Path commanded;  ///< the path timed (desired, or with lead-in and lead-out)
  std::vector<shaping::ImpulseSequence> shapers;  ///< per axis, as applied (after alignment)
  Trajectory planned;                             ///< the timed path sampled (tracking reference)
  Trajectory unshaped_command;  ///< what is shaped: planned, radius-compensated if asked
  Trajectory command;           ///< shaped (equals unshaped_command when unshaped)
  Trajectory response;          ///< simulated stage position
};

/// Reusable buffers and designed shapers for one thread (not shared between threads). A sweep
/// keeps one per worker so that a case allocates nothing once the buffers have grown.
class StudyWorkspace {
 public:
  /// The shaper of `family` for `modes` (convolved when several), designed once and then
  /// returned from the cache. The band families (fs, ls) get the band +-20 % about the mode.
  const Expected<shaping::Shaper>& shaper(shaping::Family family,
                                          const std::vector<shaping::Mode>& modes, double vtol);

  Trajectory planned, unshaped, command, response;
  std::vector<double> errors;

 private:
  std::map<std::tuple<int, std::vector<std::pair<double, double>>, double>,
           Expected<shaping::Shaper>>
      shapers_;
};

/// Runs one case and keeps only its scores, reusing `workspace`: the hot path of sweeps. Throws
/// std::invalid_argument for bad parameters; returns no solution when a shaper cannot be
/// designed for an axis.
Expected<StudyScores> score_study_case(const StudyCase& study, StudyWorkspace& workspace);

/// Runs one case and keeps everything (paths, shapers, trajectories). Same throws and
/// results as score_study_case().
Expected<StudyResult> run_study_case(const StudyCase& study);

/// Per-sample tracking error of a result over its window (FIG. 59), in time order: the
/// |response(t) - planned(t - delay)| whose max and RMS are result.tracking.
std::vector<double> tracking_errors(const StudyResult& result);

/// Twelve reference cases (the earlier `quell demo` table; quell demo now runs the sweeps of
/// quell study): unit circle and unit square, f1 = 1 Hz,
/// r in {1, 1.5}, zeta = 0.05, 10 cycles per shape, unshaped vs ZVD vs EI (V = 5%), per-axis
/// shapers aligned on their centroids, spring-damper modes, 1 kHz servo rate.
std::vector<StudyCase> demo_cases();

}  // namespace quell::evaluation
