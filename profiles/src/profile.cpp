#include "quell/profiles/profile.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "quell/core/validate.hpp"

namespace quell::profiles {

namespace {

constexpr std::string_view kUnitM = "m";
constexpr std::string_view kUnitV = "m/s";
constexpr std::string_view kUnitA = "m/s^2";
constexpr std::string_view kUnitJ = "m/s^3";

/// State at tau seconds into a constant-jerk segment (Horner form).
MotionState evaluate(const Segment& s, double tau) {
  const double j = s.jerk_m_s3;
  return {s.p0_m + tau * (s.v0_m_s + tau * (0.5 * s.a0_m_s2 + tau * (j / 6.0))),
          s.v0_m_s + tau * (s.a0_m_s2 + 0.5 * tau * j), s.a0_m_s2 + tau * j, j};
}

/// Positive root of v^2 + b v - c = 0 for b, c > 0, in a form without cancellation.
double positive_root(double b, double c) {
  return 2.0 * c / (b + std::sqrt(b * b + 4.0 * c));
}

MoveCase classify(bool velocity_reduced, bool acceleration_reduced) {
  if (velocity_reduced) {
    return acceleration_reduced ? MoveCase::kBothReduced : MoveCase::kVelocityReduced;
  }
  return acceleration_reduced ? MoveCase::kAccelerationReduced : MoveCase::kFull;
}

void validate_limits(std::string_view where, std::string_view prefix, double distance_m,
                     double v_max_m_s, double a_max_m_s2) {
  require_positive(where, "distance_m", distance_m, kUnitM);
  require_positive(where, std::string(prefix) + "v_max_m_s", v_max_m_s, kUnitV);
  require_positive(where, std::string(prefix) + "a_max_m_s2", a_max_m_s2, kUnitA);
}

}  // namespace

std::string_view to_string(ProfileKind kind) {
  switch (kind) {
    case ProfileKind::kTrapezoidal:
      return "trapezoidal";
    case ProfileKind::kSCurve:
      return "scurve";
    case ProfileKind::kParabolic:
      return "parabolic";
  }
  return "unknown";
}

ProfileKind parse_profile_kind(std::string_view text) {
  for (ProfileKind k : {ProfileKind::kTrapezoidal, ProfileKind::kSCurve, ProfileKind::kParabolic}) {
    if (text == to_string(k)) return k;
  }
  fail_input("profiles::parse_profile_kind",
             "kind = \"" + std::string(text) + "\" must be one of trapezoidal, scurve, parabolic");
}

std::string_view to_string(MoveCase move_case) {
  switch (move_case) {
    case MoveCase::kFull:
      return "full";
    case MoveCase::kVelocityReduced:
      return "velocity_reduced";
    case MoveCase::kAccelerationReduced:
      return "acceleration_reduced";
    case MoveCase::kBothReduced:
      return "both_reduced";
  }
  return "unknown";
}

MoveProfile MoveProfile::trapezoidal(double distance_m, double v_max_m_s, double a_max_m_s2) {
  constexpr std::string_view kWhere = "profiles::MoveProfile::trapezoidal";
  validate_limits(kWhere, "", distance_m, v_max_m_s, a_max_m_s2);
  return build(kWhere, ProfileKind::kTrapezoidal, distance_m, v_max_m_s, a_max_m_s2, {});
}

MoveProfile MoveProfile::s_curve(double distance_m, double v_max_m_s, double a_max_m_s2,
                                 double jerk_m_s3) {
  constexpr std::string_view kWhere = "profiles::MoveProfile::s_curve";
  validate_limits(kWhere, "", distance_m, v_max_m_s, a_max_m_s2);
  require_positive(kWhere, "jerk_m_s3", jerk_m_s3, kUnitJ);
  return build(kWhere, ProfileKind::kSCurve, distance_m, v_max_m_s, a_max_m_s2, jerk_m_s3);
}

MoveProfile MoveProfile::parabolic(double distance_m, double v_max_m_s, double a_max_m_s2,
                                   double jerk_m_s3) {
  constexpr std::string_view kWhere = "profiles::MoveProfile::parabolic";
  validate_limits(kWhere, "", distance_m, v_max_m_s, a_max_m_s2);
  require_positive(kWhere, "jerk_m_s3", jerk_m_s3, kUnitJ);
  return build(kWhere, ProfileKind::kParabolic, distance_m, v_max_m_s, a_max_m_s2, jerk_m_s3);
}

MoveProfile MoveProfile::make(ProfileKind kind, double distance_m, const Limits& limits) {
  constexpr std::string_view kWhere = "profiles::MoveProfile::make";
  validate_limits(kWhere, "limits.", distance_m, limits.v_max_m_s, limits.a_max_m_s2);
  if (limits.jerk_m_s3) {
    require_positive(kWhere, "limits.jerk_m_s3", *limits.jerk_m_s3, kUnitJ);
  } else if (kind != ProfileKind::kTrapezoidal) {
    fail_input(kWhere, "limits.jerk_m_s3 is missing; a " + std::string(to_string(kind)) +
                           " profile requires it");
  }
  const std::optional<double> jerk =
      kind == ProfileKind::kTrapezoidal ? std::nullopt : limits.jerk_m_s3;
  return build(kWhere, kind, distance_m, limits.v_max_m_s, limits.a_max_m_s2, jerk);
}

void MoveProfile::append(double duration_s, double a0_m_s2, double jerk_m_s3) {
  const double t_start = duration_s_;
  duration_s_ += duration_s;
  if (!(duration_s > 0.0)) return;
  MotionState start;
  if (segment_count_ > 0) {
    const Segment& prev = segments_[segment_count_ - 1];
    start = evaluate(prev, prev.duration_s);
  }
  segments_[segment_count_++] =
      Segment{t_start, duration_s, start.position_m, start.velocity_m_s, a0_m_s2, jerk_m_s3};
}

void MoveProfile::add_event(std::string_view name, double time_s) {
  events_[event_count_++] = EventTime{name, time_s};
}

MoveProfile MoveProfile::build(std::string_view where, ProfileKind kind, double distance_m,
                               double v_max_m_s, double a_max_m_s2,
                               std::optional<double> jerk_m_s3) {
  MoveProfile p;
  p.kind_ = kind;
  p.distance_m_ = distance_m;
  p.jerk_m_s3_ = jerk_m_s3;
  const double d = distance_m;
  double v = v_max_m_s;   // peak velocity, m/s
  double a = a_max_m_s2;  // peak acceleration, m/s^2
  bool v_reduced = false;
  bool a_reduced = false;

  switch (kind) {
    case ProfileKind::kTrapezoidal: {
      // Report Eqs. 1-3; triangle when the move is too short to reach v_max.
      if (d < v * v / a) {
        v = std::sqrt(a * d);
        v_reduced = true;
      }
      const double t1 = v / a;                           // acceleration time, s
      const double slew = v_reduced ? 0.0 : d / v - t1;  // constant-velocity time, s
      p.append(t1, a, 0.0);
      p.add_event("t1", p.duration_s_);
      p.append(std::max(0.0, slew), 0.0, 0.0);
      p.add_event("t2", p.duration_s_);
      p.append(t1, -a, 0.0);
      p.add_event("t3", p.duration_s_);
      break;
    }
    case ProfileKind::kSCurve: {
      // Report Eqs. 13-16: jerk ramps of t0 = a/j around a constant-acceleration phase, velocity
      // gained a t1 = v, so the acceleration phase lasts t0 + t1 and covers v (t0 + t1) / 2.
      const double j = *jerk_m_s3;
      if (v < a * a / j) {  // a_max is never reached: a triangle in acceleration
        a = std::sqrt(v * j);
        a_reduced = true;
      }
      if (d < v * (a / j + v / a)) {  // no slew: reduce the velocity
        v_reduced = true;
        a = a_max_m_s2;
        a_reduced = false;
        if (d >= 2.0 * a * a * a / (j * j)) {
          v = std::min(v_max_m_s, positive_root(a * a / j, a * d));  // d = v (a/j + v/a)
        } else {
          a = std::min(a_max_m_s2, std::cbrt(0.5 * d * j * j));  // d = 2 a^3 / j^2
          v = a * a / j;
          a_reduced = true;
        }
      }
      const double t0 = a / j;                                             // jerk ramp, s
      const double t_const = a_reduced ? 0.0 : std::max(0.0, v / a - t0);  // constant a, s
      const double slew = v_reduced ? 0.0 : std::max(0.0, d / v - (2.0 * t0 + t_const));
      p.append(t0, 0.0, j);
      p.add_event("t0", p.duration_s_);
      p.append(t_const, a, 0.0);
      p.add_event("t1", p.duration_s_);
      p.append(t0, a, -j);
      p.append(slew, 0.0, 0.0);
      p.add_event("t2", p.duration_s_);
      p.append(t0, 0.0, -j);
      p.append(t_const, -a, 0.0);
      p.append(t0, -a, j);
      p.add_event("t3", p.duration_s_);
      break;
    }
    case ProfileKind::kParabolic: {
      // Report Eqs. 29-36 with the slew lengthened by p4 (see the header): acceleration a over
      // [0, t1], ramp to 0 over p2 = a/j, slew, ramp to -a over p2, -a until t5.
      const double j = *jerk_m_s3;
      const auto no_slew_distance = [j](double vv, double aa) {  // m
        return vv * vv / aa + vv * aa / j - aa * aa * aa / (12.0 * j * j);
      };
      if (v < a * a / (2.0 * j)) {  // t1 = p1 - p2/2 would be negative
        a = std::sqrt(2.0 * v * j);
        a_reduced = true;
      }
      if (d < no_slew_distance(v, a)) {  // no slew: reduce the velocity
        v_reduced = true;
        a = a_max_m_s2;
        a_reduced = false;
        if (d >= (2.0 / 3.0) * a * a * a / (j * j)) {
          v = std::min(v_max_m_s, positive_root(a * a / j, a * (d + a * a * a / (12.0 * j * j))));
        } else {
          a = std::min(a_max_m_s2, std::cbrt(1.5 * d * j * j));  // d = (2/3) a^3 / j^2, t1 = 0
          v = a * a / (2.0 * j);
          a_reduced = true;
        }
      }
      const double p1 = v / a;                                   // s
      const double p2 = a / j;                                   // s
      const double p3 = d / v + a * a * a / (12.0 * v * j * j);  // p3' = x_f/v + p4, s
      const double t1 = a_reduced ? 0.0 : std::max(0.0, p1 - 0.5 * p2);
      const double slew = v_reduced ? 0.0 : std::max(0.0, p3 - p1 - p2);  // t3 - t2, s
      p.append(t1, a, 0.0);
      p.add_event("t1", p.duration_s_);
      p.append(p2, a, -j);
      p.add_event("t2", p.duration_s_);
      p.append(slew, 0.0, 0.0);
      p.add_event("t3", p.duration_s_);
      p.append(p2, 0.0, -j);
      p.add_event("t4", p.duration_s_);
      p.append(t1, -a, 0.0);
      p.add_event("t5", p.duration_s_);
      break;
    }
  }
  p.v_peak_m_s_ = v;
  p.a_peak_m_s2_ = a;
  p.move_case_ = classify(v_reduced, a_reduced);
  if (!std::isfinite(p.duration_s_) || !(p.duration_s_ > 0.0) || !std::isfinite(v) || !(v > 0.0) ||
      !std::isfinite(a) || !(a > 0.0)) {
    fail_input(where, "the limits are outside the numerical range: distance_m = " +
                          format_number(d) + " m, v_max_m_s = " + format_number(v_max_m_s) +
                          " m/s, a_max_m_s2 = " + format_number(a_max_m_s2) +
                          " m/s^2 give a non-finite or empty profile");
  }
  return p;
}

MotionState MoveProfile::at(double t_s) const {
  if (std::isnan(t_s)) fail_input("profiles::MoveProfile::at", "t_s = nan s must not be NaN");
  if (t_s < 0.0) return {};
  if (t_s >= duration_s_) return {distance_m_, 0.0, 0.0, 0.0};
  std::size_t i = segment_count_ - 1;
  while (i > 0 && t_s < segments_[i].t_start_s) --i;
  return evaluate(segments_[i], t_s - segments_[i].t_start_s);
}

Metrics MoveProfile::metrics(double frequency_hz) const {
  require_positive("profiles::MoveProfile::metrics", "frequency_hz", frequency_hz, "Hz");
  const double f = frequency_hz;
  Metrics m;
  switch (kind_) {
    case ProfileKind::kTrapezoidal:  // events t1, t2, t3
      m.m1 = events_[0].time_s * f;
      m.m2 = events_[1].time_s * f;
      break;
    case ProfileKind::kSCurve:  // events t0, t1, t2, t3
      m.m0 = events_[0].time_s * f;
      m.m1 = events_[1].time_s * f;
      m.m2 = events_[2].time_s * f;
      break;
    case ProfileKind::kParabolic:  // events t1, t2, t3, t4, t5
      m.m1 = events_[3].time_s * f;
      m.m2 = events_[0].time_s * f;
      m.n1 = (events_[2].time_s - events_[0].time_s) * f - 0.5;
      m.n2 = a_peak_m_s2_ / *jerk_m_s3_ * f;
      break;
  }
  return m;
}

}  // namespace quell::profiles
