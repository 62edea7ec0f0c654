#pragma once
/// Timing along a path: turning a geometric Path into a time law s(t) and sampled
/// per-axis setpoints: constant speed, rest-to-rest profiled moves between corners, or a
/// feed-limited plan of a whole toolpath with corners taken by stopping, at a junction speed
/// or blended (time_toolpath).

#include <cstddef>
#include <optional>
#include <variant>
#include <vector>

#include "quell/core/signal.hpp"
#include "quell/geometry/path.hpp"
#include "quell/planner/toolpath.hpp"
#include "quell/profiles/profile.hpp"

namespace quell::planner {

/// The report's idealisation (DIGEST §4): the whole path at one constant speed, starting and
/// ending at rest with a velocity step, corners taken without slowing down.
struct ConstantSpeed {
  double speed_m_s = 0.0;  ///< > 0
};

/// Rest-to-rest profiled moves between corners: the path is split at every corner (tangent
/// turning by more than the corner tolerance) and each piece is one move of the given kind
/// under the limits, which apply along the path. The machine stops at each corner.
struct Profiled {
  profiles::ProfileKind kind = profiles::ProfileKind::kTrapezoidal;
  profiles::Limits limits;
};

using TimingLaw = std::variant<ConstantSpeed, Profiled>;

struct TimingOptions {
  TimingLaw law = ConstantSpeed{0.1};
  /// A joint whose tangent turns by more than this is a corner (rad, in [0, pi)).
  double corner_tolerance_rad = 1e-6;
};

/// Constant acceleration along the path: s(t) = v0 t + a t^2 / 2 from the move's start.
struct Ramp {
  double v0_m_s = 0.0;
  double a_m_s2 = 0.0;
};

/// Constant jerk along the path: s(t) = v0 t + a0 t^2 / 2 + jerk t^3 / 6 from the move's start.
/// time_toolpath with jerk limits builds every change of speed from three of them (jerk +j,
/// 0, -j: an S-curve from zero to zero acceleration) and cruises with jerk = a0 = 0.
struct JerkPiece {
  double v0_m_s = 0.0;
  double a0_m_s2 = 0.0;
  double jerk_m_s3 = 0.0;
};

/// One move along the path from arc length s_start_m to s_start_m + length_m. At most one of
/// profile / ramp / jerk is set; none: constant speed length_m / duration_s.
struct TimedMove {
  double s_start_m = 0.0;
  double length_m = 0.0;
  double t_start_s = 0.0;
  double duration_s = 0.0;
  std::optional<profiles::MoveProfile> profile;  ///< empty for ConstantSpeed
  std::optional<Ramp> ramp;                      ///< set by time_toolpath without jerk limits
  std::optional<JerkPiece> jerk;                 ///< set by time_toolpath with jerk limits
};

/// A path with a time law. Value type; copies the path.
class TimedPath {
 public:
  TimedPath(geometry::Path path, std::vector<TimedMove> moves);

  [[nodiscard]] const geometry::Path& path() const { return path_; }
  [[nodiscard]] const std::vector<TimedMove>& moves() const { return moves_; }
  /// Time from the start of the first move to the end of the last, s.
  [[nodiscard]] double duration_s() const;
  /// Arc length reached at time t_s (s): 0 before the start, the path length after the end.
  [[nodiscard]] double arc_length_at(double t_s) const;
  /// Speed along the path at t_s, m/s (0 outside the moves).
  [[nodiscard]] double speed_at(double t_s) const;
  /// Position at t_s, m.
  [[nodiscard]] geometry::Point point_at(double t_s) const;

 private:
  geometry::Path path_;
  std::vector<TimedMove> moves_;
};

/// Times a path. Throws std::invalid_argument for a non-positive speed or limit, a missing
/// jerk where the profile needs one, or a tolerance outside [0, pi).
TimedPath time_path(const geometry::Path& path, const TimingOptions& options);

/// Limits of one machine axis.
struct AxisLimits {
  double v_max_m_s = 0.0;   ///< > 0
  double a_max_m_s2 = 0.0;  ///< > 0
  /// Jerk limit, m/s^3, finite and > 0 when given; empty: acceleration-limited timing (today's
  /// trapezoids). Give it for every axis or for none.
  std::optional<double> j_max_m_s3;
};

/// How time_toolpath takes a corner (a joint whose tangent turns by more than
/// corner_tolerance_rad).
enum class CornerMode {
  kStop,  ///< come to rest at every corner (with jerk limits also where the curvature steps:
          ///< line-arc and arc-arc joins of different curvature), so jerk stays bounded
  kJunctionDeviation,  ///< pass at v = sqrt(a delta c / (1 - c)), c = cos(turn / 2)
  kBlend,  ///< replace line-line feed corners by arcs within blend_tolerance_m (blend_corners)
           ///< and stop at the remaining corners (at arcs and rapids): acceleration stays bounded
};

/// Options of time_toolpath().
struct FeedTiming {
  /// Per-axis limits, x then y (exactly 2).
  std::vector<AxisLimits> axes;
  /// Speed of rapid (G0) moves along the path, m/s, > 0 (further limited by the axes).
  double rapid_speed_m_s = 0.0;
  CornerMode corners = CornerMode::kJunctionDeviation;
  /// kJunctionDeviation: the deviation delta, m, > 0.
  double junction_deviation_m = 1e-5;
  /// kBlend: largest distance of the blended path from a corner point, m, > 0.
  double blend_tolerance_m = 1e-5;
  /// A joint turning by more than this is a corner (rad, in [0, pi)).
  double corner_tolerance_rad = 1e-6;
};

/// Times a toolpath under per-axis limits. On a line with unit direction u the path speed is
/// limited to min(feed, min_i v_max_i / |u_i|), the acceleration to min_i a_max_i / |u_i| and
/// the jerk to min_i j_max_i / |u_i|, so every axis stays within its limits. On an arc of
/// radius R, with a = min_i a_max_i and j = min_i j_max_i, the speed is limited to min(feed,
/// min_i v_max_i, sqrt(a R / sqrt 2)) and the tangential acceleration to a / sqrt 2, so the
/// acceleration vector (tangential and centripetal) has norm <= a. With jerk limits the jerk
/// vector on an arc is (j_t - v^3 / R^2) T + (3 v a_t / R) N; the split bounds each part by
/// j / sqrt 5 (|j_t| and v^3 / R^2 each, so the tangential part <= 2 j / sqrt 5, and 3 v a_t / R
/// by lowering a_t to j R / (3 sqrt 5 v_arc)), so its norm is <= j: the arc speed is further
/// limited to (j R^2 / sqrt 5)^(1/3), the tangential jerk to j / sqrt 5.
///
/// Without jerk limits every segment is a trapezoid (Ramp moves). With them every change of
/// speed is the time-optimal S-curve between zero accelerations (JerkPiece moves: jerk +-j
/// until the acceleration reaches a, or less for small changes): the acceleration is zero at
/// every joint, and the forward-backward pass uses the exact reachable speed of that S-curve
/// over the segment (reachable_speed_m_s). Zero acceleration at joints is the only slowdown
/// against a free time-optimal law: it costs time where a speed change spans several segments.
///
/// Corners as options.corners says. At a junction the velocity changes direction at once: the
/// per-axis acceleration and jerk there are not bounded, by the junction-deviation model's
/// design. In kBlend the speed passes line-arc joins (the blends, and tangent arcs of the
/// program) where the curvature steps, so the centripetal acceleration steps: the acceleration
/// stays bounded but the per-axis jerk there is not. In kStop with jerk limits the machine
/// also stops where the curvature steps, so the per-axis jerk is bounded everywhere. The
/// machine starts and ends at rest, stops at every dwell and waits there. The result's path is
/// the blended one for kBlend.
/// Throws std::invalid_argument for a toolpath without moves, a limit that is not finite and
/// > 0, a jerk limit on one axis only, axes.size() != 2 or a tolerance out of range.
TimedPath time_toolpath(const Toolpath& toolpath, const FeedTiming& options);

/// Largest speed reachable from v0_m_s over length_m when accelerating with |acceleration| <=
/// a_max_m_s2 from and back to zero acceleration: without a jerk limit sqrt(v0^2 + 2 a L);
/// with one, the exact inverse of speed_change_length_m (a cubic for changes dv <= a^2 / j,
/// else a quadratic). Throws std::invalid_argument unless v0 and length are finite and >= 0
/// and the limits finite and > 0.
double reachable_speed_m_s(double v0_m_s, double length_m, double a_max_m_s2,
                           std::optional<double> jerk_m_s3);

/// Length, m, of the quickest change of speed between v0_m_s and v1_m_s (either direction)
/// from zero to zero acceleration under a_max_m_s2 and the jerk limit: (v0 + v1) / 2 times the
/// duration, dv / a (+ a / j) when dv >= a^2 / j, 2 sqrt(dv / j) otherwise; without jerk
/// |v1^2 - v0^2| / (2 a). Same throws as reachable_speed_m_s (speeds finite and >= 0).
double speed_change_length_m(double v0_m_s, double v1_m_s, double a_max_m_s2,
                             std::optional<double> jerk_m_s3);

/// Largest |first|, |second| and |third| finite difference of each axis of a uniformly sampled
/// trajectory: (x[k+1] - x[k]) / dt, (x[k+1] - 2 x[k] + x[k-1]) / dt^2 and (x[k+2] - 3 x[k+1] +
/// 3 x[k] - x[k-1]) / dt^3. Each is a weighted mean (B-spline weights) of the true derivative,
/// so none exceeds the true peak speed, acceleration or jerk where the motion's velocity
/// (for the second) and acceleration (for the third) are continuous.
struct AxisPeak {
  double v_m_s = 0.0;
  double a_m_s2 = 0.0;
  double j_m_s3 = 0.0;
};
std::vector<AxisPeak> peak_rates(const Trajectory& trajectory);

/// Samples the timed path per axis (x, y) at servo_rate_hz from t = 0 until the end of the
/// last move plus hold_s (the machine commanded to rest at the end point). Throws
/// std::invalid_argument for a non-positive rate or negative hold.
Trajectory sample(const TimedPath& timed, double servo_rate_hz, double hold_s = 0.0);

/// How sample_into evaluates points on arcs.
enum class ArcSampling {
  /// Every point from its angle (cos, sin), exactly TimedPath::point_at.
  kExact,
  /// On an arc traversed at constant speed (a single move without profile, ramp or jerk: the
  /// rotation is used only then), each point is the previous one rotated about the
  /// centre by the constant step angle, re-anchored on the exact point every 64 samples: no
  /// trigonometry for 63 of 64 samples; within 1e-14 of the exact point per metre of radius.
  kRotation,
};

/// sample() into `out`, reusing its buffers (no allocation once they are large enough): the
/// hot path of sweeps. With kExact the same samples, bit for bit, as sample(); the path is
/// walked in time order instead of searched per sample. Same throws as sample().
void sample_into(const TimedPath& timed, double servo_rate_hz, double hold_s, Trajectory& out,
                 ArcSampling arcs = ArcSampling::kExact);

/// Number of samples sample() takes: ceil((duration + hold_s) * servo_rate_hz) + 1.
std::size_t sample_count(const TimedPath& timed, double servo_rate_hz, double hold_s);

}  // namespace quell::planner
