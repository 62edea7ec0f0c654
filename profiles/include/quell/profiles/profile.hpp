#pragma once
/// Rest-to-rest point-to-point moves: trapezoidal, S-curve and parabolic velocity profiles, and
/// the vibration metrics of report CR-189439, "Tuning Trapezoidal, S-Curve, and Parabolic
/// Profiles for Vibration Reduction" (report pages 65-72, Eqs. 1-43).
///
/// A move goes from position 0 m at rest (t = 0 s) to position D > 0 m at rest (t = duration).
/// It is stored as at most seven segments of constant jerk; the acceleration may jump between
/// segments (trapezoid: steps; parabolic: a step at the start and at the end). Units are SI:
/// m, s, m/s, m/s^2, m/s^3, and frequencies in Hz.
///
/// The metrics tell where a mode of frequency f is not excited. With an undamped mode the residual
/// vibration after the move is proportional to |integral a(t) exp(-i 2 pi f t) dt|, and:
/// - trapezoid: zero when m1 = t1 f or m2 = t2 f is an integer (report Eqs. 7-12);
/// - S-curve: zero when m0 = t0 f, m1 = t1 f or m2 = t2 f is an integer (Eqs. 20-28);
/// - parabolic: see Metrics; the report's rule (Eqs. 41-42) is not sufficient and is corrected
///   there.
///
/// Corrections of the report (checked by integration and quadrature in tests/profiles):
/// - Parabolic times. With the printed Eqs. 32-36 the move covers x_f - v p4 only, not x_f (the
///   parameter p4 = a^3 / (12 v j^2) is printed but never used: the OCR lost where it goes).
///   Quell lengthens the slew by p4: t3, t4 and t5 use p3' = x_f / v + p4, and the move ends
///   exactly at x_f.
/// - Parabolic metrics: see Metrics.
/// - The trapezoid example before FIG. 70 prints m2 = 3 for v_max = 2, x_f = 3, f = 1; Eq. 8
///   gives m2 = 1.5 (DIGEST section 3).

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string_view>

namespace quell::profiles {

/// The velocity profile family.
enum class ProfileKind { kTrapezoidal, kSCurve, kParabolic };

/// "trapezoidal", "scurve" or "parabolic".
std::string_view to_string(ProfileKind kind);

/// Parses "trapezoidal", "scurve" or "parabolic" (exact, lower case).
/// Throws std::invalid_argument naming the bad text and the allowed values.
ProfileKind parse_profile_kind(std::string_view text);

/// Requested limits of a move. All must be finite and > 0.
struct Limits {
  double v_max_m_s = 0.0;   ///< maximum velocity, m/s
  double a_max_m_s2 = 0.0;  ///< maximum acceleration, m/s^2
  /// Maximum jerk, m/s^3: required for S-curve and parabolic profiles. The trapezoid does not use
  /// it, but a value that is present must still be finite and > 0.
  std::optional<double> jerk_m_s3;
};

/// The commanded state at one instant.
struct MotionState {
  double position_m = 0.0;
  double velocity_m_s = 0.0;
  double acceleration_m_s2 = 0.0;
  double jerk_m_s3 = 0.0;
};

/// One piece of constant jerk: for 0 <= tau < duration_s, with tau = t - t_start_s,
/// position = p0 + v0 tau + a0 tau^2 / 2 + jerk tau^3 / 6.
struct Segment {
  double t_start_s = 0.0;   ///< start time, s
  double duration_s = 0.0;  ///< length, s (> 0; empty phases are not stored)
  double p0_m = 0.0;        ///< position at t_start_s, m
  double v0_m_s = 0.0;      ///< velocity at t_start_s, m/s
  double a0_m_s2 = 0.0;     ///< acceleration at t_start_s (right limit), m/s^2
  double jerk_m_s3 = 0.0;   ///< constant jerk over the segment, m/s^3
};

/// One of the report's named times of a profile (for example "t1").
struct EventTime {
  std::string_view name;
  double time_s = 0.0;
};

/// Which requested limits a move actually reaches.
enum class MoveCase {
  kFull,                 ///< v_max and a_max both reached
  kVelocityReduced,      ///< short move: peak velocity < v_max; a_max reached
  kAccelerationReduced,  ///< v_max reached, a_max not (S-curve: v_max < a^2/j;
                         ///< parabolic: v_max < a^2/(2 j))
  kBothReduced,          ///< very short move: neither reached
};

/// "full", "velocity_reduced", "acceleration_reduced" or "both_reduced".
std::string_view to_string(MoveCase move_case);

/// Vibration metrics of a move for one mode of frequency f (Hz), dimensionless (cycles). Only the
/// metrics of the profile's kind are set; all use the actual peak velocity v and acceleration a.
///
/// - Trapezoid (Eqs. 7-8): m1 = t1 f, m2 = t2 f with t1 = v / a, t2 = D / v.
/// - S-curve (Eqs. 20-22): m0 = t0 f, m1 = t1 f, m2 = t2 f with t0 = a / j, t1 = v / a,
///   t2 = D / v.
/// - Parabolic (Eqs. 37-40, with the corrected event times): m1 = t4 f, m2 = t1 f,
///   n1 = (t3 - t1) f - 0.5, n2 = p2 f with p2 = a / j.
///
/// Correction of the report for the parabolic profile. Its jerk is an impulse of size a at 0 and
/// at t5 (the acceleration steps) plus -j over [t1, t2] and [t3, t4], so the vibration is
/// proportional to
///   |a (1 + z^t5) - (j / (i w)) (1 - z^p2) (z^t1 + z^t3)|,  z^t = exp(-i w t), w = 2 pi f.
/// The second term vanishes when n1 or n2 is an integer (as the report says); the first vanishes
/// if and only if t5 f = m1 + m2 is an integer + 0.5 (t5 = t4 + t1). The report's "good" rule (m1
/// or m2 integer, and n1 or n2 integer, Eqs. 41-42) therefore leaves a residual of 2 a |cos(pi m2)|
/// resp. 2 a |cos(pi m1)| (over w); its "bad" rule (m1, m2 both integer + 0.5) is right. The exact
/// sufficient rule is: m1 + m2 = integer + 0.5, and n1 or n2 integer.
struct Metrics {
  std::optional<double> m0;
  std::optional<double> m1;
  std::optional<double> m2;
  std::optional<double> n1;
  std::optional<double> n2;
};

/// A rest-to-rest move of one axis from 0 m to distance_m() m. A small value type; no method
/// allocates.
///
/// Short moves (the profile's kind decides; see MoveCase):
/// - Trapezoid: if D < v^2 / a the velocity peaks at sqrt(a D) (triangle).
/// - S-curve (report's shape: jerk +j for t0 = a/j, constant a, jerk -j for t0; the velocity
///   gained is a t1 = v, so acceleration lasts t0 + t1 and needs t1 >= t0): if v_max < a^2 / j the
///   acceleration peaks at sqrt(v_max j); if D < v (a/j + v/a) the velocity is reduced to solve
///   D = v (a/j + v/a), and if then v < a^2/j, both drop to a = (D j^2 / 2)^(1/3), v = a^2 / j.
/// - Parabolic (acceleration a over [0, t1], linear to 0 over [t1, t2], zero over [t2, t3], linear
///   to -a over [t3, t4], -a until t5, then 0): if v_max < a^2 / (2 j) then t1 would be negative
///   and the acceleration peaks at sqrt(2 v_max j); if the slew would be negative the velocity is
///   reduced to solve v^2/a + v a/j - a^3 / (12 j^2) = D, and if then t1 < 0, t1 = 0 with
///   a = (1.5 D j^2)^(1/3), v = a^2 / (2 j).
///
/// Numerical range: the limits must be such that D, v^2/a, a^2/j and a^3/j^2 are finite doubles;
/// otherwise the factories throw std::invalid_argument.
class MoveProfile {
 public:
  /// Trapezoidal velocity profile (report Eqs. 1-3): acceleration +a_max, slew, -a_max.
  /// distance_m (m), v_max_m_s (m/s), a_max_m_s2 (m/s^2): finite and > 0, else throws
  /// std::invalid_argument.
  static MoveProfile trapezoidal(double distance_m, double v_max_m_s, double a_max_m_s2);

  /// S-curve velocity profile (report Eqs. 13-16). distance_m (m), v_max_m_s (m/s),
  /// a_max_m_s2 (m/s^2), jerk_m_s3 (m/s^3): finite and > 0, else throws std::invalid_argument.
  static MoveProfile s_curve(double distance_m, double v_max_m_s, double a_max_m_s2,
                             double jerk_m_s3);

  /// Parabolic velocity profile (report Eqs. 29-36, slew lengthened by p4; see the file comment).
  /// distance_m (m), v_max_m_s (m/s), a_max_m_s2 (m/s^2), jerk_m_s3 (m/s^3): finite and > 0,
  /// else throws std::invalid_argument.
  static MoveProfile parabolic(double distance_m, double v_max_m_s, double a_max_m_s2,
                               double jerk_m_s3);

  /// Any kind from a Limits. Throws std::invalid_argument if distance_m or a limit is not finite
  /// and > 0, or if limits.jerk_m_s3 is missing for an S-curve or parabolic profile.
  static MoveProfile make(ProfileKind kind, double distance_m, const Limits& limits);

  [[nodiscard]] ProfileKind kind() const { return kind_; }
  /// Move distance D, m.
  [[nodiscard]] double distance_m() const { return distance_m_; }
  /// Total move time, s (trapezoid t1 + t2, S-curve t0 + t1 + t2, parabolic t5).
  [[nodiscard]] double duration_s() const { return duration_s_; }

  /// Exact state at time t_s (s). Right-continuous: at a segment boundary the acceleration and
  /// jerk are those of the segment that starts there. For t_s < 0 the axis rests at 0; for
  /// t_s >= duration_s() it rests at exactly distance_m() (all derivatives 0). t_s = +-inf is
  /// allowed; NaN throws std::invalid_argument. Does not allocate.
  [[nodiscard]] MotionState at(double t_s) const;

  /// Peak velocity actually reached, m/s (<= v_max).
  [[nodiscard]] double peak_velocity_m_s() const { return v_peak_m_s_; }
  /// Peak |acceleration| actually reached, m/s^2 (<= a_max).
  [[nodiscard]] double peak_acceleration_m_s2() const { return a_peak_m_s2_; }
  /// The jerk limit used, m/s^3; empty for a trapezoid.
  [[nodiscard]] std::optional<double> jerk_m_s3() const { return jerk_m_s3_; }
  /// Which requested limits were reached (short-move case).
  [[nodiscard]] MoveCase move_case() const { return move_case_; }

  /// The report's metrics for a mode of frequency_hz (Hz, finite and > 0, else throws
  /// std::invalid_argument). See Metrics.
  [[nodiscard]] Metrics metrics(double frequency_hz) const;

  /// The constant-jerk segments, in time order, contiguous from 0 to duration_s().
  [[nodiscard]] std::span<const Segment> segments() const {
    return {segments_.data(), segment_count_};
  }

  /// The report's named times, s: trapezoid t1, t2, t3; S-curve t0, t1, t2, t3; parabolic t1..t5
  /// (corrected). Times of phases that a short move removes coincide (for example t1 = t2).
  [[nodiscard]] std::span<const EventTime> event_times() const {
    return {events_.data(), event_count_};
  }

 private:
  static constexpr std::size_t kMaxSegments = 7;
  static constexpr std::size_t kMaxEvents = 5;

  MoveProfile() = default;
  /// Builds a validated profile; `where` names the public function for errors.
  static MoveProfile build(std::string_view where, ProfileKind kind, double distance_m,
                           double v_max_m_s, double a_max_m_s2, std::optional<double> jerk_m_s3);
  /// Appends a segment starting where the previous one ends (skipped when duration_s == 0).
  void append(double duration_s, double a0_m_s2, double jerk_m_s3);
  void add_event(std::string_view name, double time_s);

  ProfileKind kind_ = ProfileKind::kTrapezoidal;
  MoveCase move_case_ = MoveCase::kFull;
  double distance_m_ = 0.0;
  double duration_s_ = 0.0;
  double v_peak_m_s_ = 0.0;
  double a_peak_m_s2_ = 0.0;
  std::optional<double> jerk_m_s3_;
  std::array<Segment, kMaxSegments> segments_{};
  std::size_t segment_count_ = 0;
  std::array<EventTime, kMaxEvents> events_{};
  std::size_t event_count_ = 0;
};

}  // namespace quell::profiles
