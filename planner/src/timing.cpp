#include "quell/planner/timing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "quell/core/validate.hpp"

namespace quell::planner {

TimedPath::TimedPath(geometry::Path path, std::vector<TimedMove> moves)
    : path_(std::move(path)), moves_(std::move(moves)) {
  if (moves_.empty())
    fail_input("planner::TimedPath", "moves is empty; a timed path needs at least 1");
}

double TimedPath::duration_s() const {
  return moves_.back().t_start_s + moves_.back().duration_s;
}

namespace {
// The move active at t (the last one whose start is <= t).
const TimedMove& move_at(const std::vector<TimedMove>& moves, double t_s) {
  auto it = std::upper_bound(moves.begin(), moves.end(), t_s,
                             [](double t, const TimedMove& m) { return t < m.t_start_s; });
  return it == moves.begin() ? moves.front() : *(it - 1);
}
}  // namespace

double TimedPath::arc_length_at(double t_s) const {
  if (!(t_s > 0.0)) return 0.0;
  if (t_s >= duration_s()) return path_.length_m();
  const TimedMove& m = move_at(moves_, t_s);
  const double local = t_s - m.t_start_s;
  double s = 0.0;
  if (m.jerk) {
    const double tl = std::min(local, m.duration_s);
    const JerkPiece& p = *m.jerk;
    s = std::clamp(tl * (p.v0_m_s + tl * (0.5 * p.a0_m_s2 + tl * p.jerk_m_s3 / 6.0)), 0.0,
                   m.length_m);
  } else if (m.ramp) {
    const double tl = std::min(local, m.duration_s);
    s = std::clamp(m.ramp->v0_m_s * tl + 0.5 * m.ramp->a_m_s2 * tl * tl, 0.0, m.length_m);
  } else if (m.profile) {
    s = m.profile->at(local).position_m;
  } else {
    s = m.length_m * std::min(1.0, local / m.duration_s);
  }
  return std::min(path_.length_m(), m.s_start_m + s);
}

double TimedPath::speed_at(double t_s) const {
  if (!(t_s >= 0.0) || t_s >= duration_s()) return 0.0;
  const TimedMove& m = move_at(moves_, t_s);
  const double local = t_s - m.t_start_s;
  if (m.jerk) {
    const double tl = std::min(local, m.duration_s);
    return m.jerk->v0_m_s + tl * (m.jerk->a0_m_s2 + 0.5 * tl * m.jerk->jerk_m_s3);
  }
  if (m.ramp) return m.ramp->v0_m_s + m.ramp->a_m_s2 * std::min(local, m.duration_s);
  if (m.profile) return m.profile->at(local).velocity_m_s;
  return local < m.duration_s ? m.length_m / m.duration_s : 0.0;
}

geometry::Point TimedPath::point_at(double t_s) const {
  return path_.point_at(arc_length_at(t_s));
}

TimedPath time_path(const geometry::Path& path, const TimingOptions& options) {
  constexpr const char* kWhere = "planner::time_path";
  require_in_range(kWhere, "corner_tolerance_rad", options.corner_tolerance_rad, 0.0, true,
                   3.141592653589793, false, "rad");
  std::vector<TimedMove> moves;
  if (const auto* cs = std::get_if<ConstantSpeed>(&options.law)) {
    require_positive(kWhere, "speed_m_s", cs->speed_m_s, "m/s");
    moves.push_back({0.0, path.length_m(), 0.0, path.length_m() / cs->speed_m_s, std::nullopt,
                     std::nullopt, std::nullopt});
    return TimedPath(path, std::move(moves));
  }
  const auto& pr = std::get<Profiled>(options.law);
  // Break points: path start, every corner, path end.
  std::vector<double> breaks{0.0};
  for (std::size_t i : path.corner_indices(options.corner_tolerance_rad))
    breaks.push_back(path.segment_start_s_m(i));
  breaks.push_back(path.length_m());
  double t = 0.0;
  for (std::size_t b = 0; b + 1 < breaks.size(); ++b) {
    const double len = breaks[b + 1] - breaks[b];
    if (!(len > 0.0)) continue;
    profiles::MoveProfile p = profiles::MoveProfile::make(pr.kind, len, pr.limits);
    moves.push_back({breaks[b], len, t, p.duration_s(), p, std::nullopt, std::nullopt});
    t += p.duration_s();
  }
  return TimedPath(path, std::move(moves));
}

namespace {

// Speed, tangential-acceleration and tangential-jerk limits of one segment under the per-axis
// limits (jerk: infinity without jerk limits).
struct SegmentLimits {
  double v_m_s;
  double a_m_s2;
  double j_m_s3;
};

constexpr double kInf = std::numeric_limits<double>::infinity();

SegmentLimits segment_limits(const geometry::Segment& seg, double feed_m_s,
                             const std::vector<AxisLimits>& axes) {
  double a_min = kInf, v_min = kInf, j_min = kInf;
  for (const AxisLimits& ax : axes) {
    a_min = std::min(a_min, ax.a_max_m_s2);
    v_min = std::min(v_min, ax.v_max_m_s);
    if (ax.j_max_m_s3) j_min = std::min(j_min, *ax.j_max_m_s3);
  }
  if (seg.is_arc()) {
    // Tangential and centripetal parts each a / sqrt 2: the vector's norm stays <= a.
    const double a_part = a_min / std::sqrt(2.0);
    const double r = seg.as_arc().radius_m;
    const double v = std::min({feed_m_s, v_min, std::sqrt(a_part * r)});
    if (j_min == kInf) return {v, a_part, kInf};
    // Jerk (j_t - v^3 / R^2) T + (3 v a_t / R) N: |j_t|, v^3 / R^2 and 3 v a_t / R each
    // <= j / sqrt 5, so the norm is <= sqrt(2^2 + 1) j / sqrt 5 = j.
    const double j_part = j_min / std::sqrt(5.0);
    const double v_j = std::min(v, std::cbrt(j_part * r * r));
    return {v_j, std::min(a_part, j_part * r / (3.0 * v_j)), j_part};
  }
  const geometry::Point u = seg.start_tangent();
  double v = feed_m_s, a = kInf, j = kInf;
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const double c = std::abs(u[static_cast<Eigen::Index>(i)]);
    if (c > 0.0) {
      v = std::min(v, axes[i].v_max_m_s / c);
      a = std::min(a, axes[i].a_max_m_s2 / c);
      if (axes[i].j_max_m_s3) j = std::min(j, *axes[i].j_max_m_s3 / c);
    }
  }
  return {v, a, j};
}

// Signed curvature of a segment, 1/m (0 on lines, +-1/R on arcs by the sweep's sense).
double curvature_per_m(const geometry::Segment& seg) {
  if (!seg.is_arc()) return 0.0;
  const geometry::Arc& a = seg.as_arc();
  return (a.sweep_rad > 0.0 ? 1.0 : -1.0) / a.radius_m;
}

// The quickest change of speed by dv >= 0 from zero to zero acceleration under a and j (j may
// be infinite: a trapezoid's ramp): jerk +j for t_jerk, constant a_peak for t_const, jerk -j
// for t_jerk.
struct SpeedChange {
  double a_peak_m_s2;
  double t_jerk_s;
  double t_const_s;
  [[nodiscard]] double duration_s() const { return 2.0 * t_jerk_s + t_const_s; }
};

SpeedChange speed_change(double dv, double a, double j) {
  if (!(dv > 0.0)) return {0.0, 0.0, 0.0};
  if (dv * j <= a * a) {  // a is not reached: a triangle of acceleration
    const double tj = std::sqrt(dv / j);
    return {j * tj, tj, 0.0};
  }
  const double tj = a / j;  // 0 for an infinite j
  return {a, tj, std::max(0.0, dv / a - tj)};
}

// The velocity of an S-curve is point-symmetric about its middle, so the length is the mean
// speed times the duration.
double change_length(double v0, double v1, double a, double j) {
  return 0.5 * (v0 + v1) * speed_change(std::abs(v1 - v0), a, j).duration_s();
}

double reachable(double v0, double len, double a, double j) {
  if (j == kInf) return std::sqrt(v0 * v0 + 2.0 * a * len);
  if (!(len > 0.0)) return v0;
  const double dv_a = a * a / j;  // the change at which a is just reached
  if (len <= (2.0 * v0 + dv_a) * a / j) {
    // len = (2 v0 + dv) sqrt(dv / j): with x = sqrt(dv), x^3 + p x + q = 0, p = 2 v0 >= 0,
    // q = -len sqrt(j) < 0, one real root. Cardano's x = w - p / (3 w) cancels when p is large;
    // with y = -p / (3 w), x = w + y = (w^3 + y^3) / (w^2 - w y + y^2) = -q / (w^2 + w z + z^2),
    // z = -y > 0, has only positive terms.
    const double p = 2.0 * v0, q = -len * std::sqrt(j);
    const double w = std::cbrt(-0.5 * q + std::sqrt(0.25 * q * q + p * p * p / 27.0));
    const double z = p / (3.0 * w);
    const double x = -q / (w * w + w * z + z * z);
    return v0 + x * x;
  }
  // 2 len = (2 v0 + dv)(dv / a + a / j): dv^2 + B dv + C = 0 with C < 0 (stable root).
  const double b = 2.0 * v0 + dv_a;
  const double c = 2.0 * v0 * dv_a - 2.0 * a * len;
  return v0 + -2.0 * c / (b + std::sqrt(b * b - 4.0 * c));
}

// Validates the inputs of reachable_speed_m_s and speed_change_length_m: v0 and a second
// quantity (a length or a speed) finite and >= 0, the limits finite and > 0.
void check_speed_inputs(const char* where, double v0, const char* name, double value,
                        const char* unit, double a, std::optional<double> j) {
  require_non_negative(where, "v0_m_s", v0, "m/s");
  require_non_negative(where, name, value, unit);
  require_positive(where, "a_max_m_s2", a, "m/s^2");
  if (j) require_positive(where, "jerk_m_s3", *j, "m/s^3");
}

// Appends moves covering [s, s + length] from time t on; skips empty ones.
struct MoveSink {
  std::vector<TimedMove>& moves;
  double& t;
  double s;
  void ramp(double length, double v0, double acc, double duration) {
    if (!(length > 0.0) || !(duration > 0.0)) return;
    moves.push_back({s, length, t, duration, std::nullopt, Ramp{v0, acc}, std::nullopt});
    s += length;
    t += duration;
  }
  // One constant-jerk piece from speed v and acceleration acc; leaves them at its end.
  void piece(double duration, double& v, double& acc, double jerk) {
    if (!(duration > 0.0)) return;
    const double len = duration * (v + duration * (0.5 * acc + duration * jerk / 6.0));
    if (len > 0.0) {
      moves.push_back({s, len, t, duration, std::nullopt, std::nullopt, JerkPiece{v, acc, jerk}});
      s += len;
      t += duration;
    }
    v += duration * (acc + 0.5 * duration * jerk);
    acc += duration * jerk;
  }
  // The S-curve from v_from to v_to (three pieces).
  void change(double v_from, double v_to, double a, double j) {
    const SpeedChange c = speed_change(std::abs(v_to - v_from), a, j);
    const double sign = v_to >= v_from ? 1.0 : -1.0;
    double v = v_from, acc = 0.0;
    piece(c.t_jerk_s, v, acc, sign * j);
    acc = sign * c.a_peak_m_s2;  // j t_jerk, up to rounding
    piece(c.t_const_s, v, acc, 0.0);
    piece(c.t_jerk_s, v, acc, -sign * j);
  }
};

// Appends the trapezoid from v_start to v_end over one segment (cruise at v_cap) as ramps.
void append_trapezoid(MoveSink& out, double len, double v_start, double v_end, double v_cap,
                      double a) {
  const double d_up = (v_cap * v_cap - v_start * v_start) / (2.0 * a);
  const double d_down = (v_cap * v_cap - v_end * v_end) / (2.0 * a);
  double v_peak = v_cap, d1 = d_up, d3 = d_down;
  if (d_up + d_down > len) {
    v_peak = std::sqrt(std::max(0.0, (2.0 * a * len + v_start * v_start + v_end * v_end) / 2.0));
    v_peak = std::max({v_peak, v_start, v_end});  // rounding only
    d1 = std::clamp((v_peak * v_peak - v_start * v_start) / (2.0 * a), 0.0, len);
    d3 = len - d1;
  }
  const double d2 = std::max(0.0, len - d1 - d3);
  out.ramp(d1, v_start, a, (v_peak - v_start) / a);
  out.ramp(d2, v_peak, 0.0, d2 / v_peak);
  out.ramp(len - d1 - d2, v_peak, -a, (v_peak - v_end) / a);
}

// Appends the jerk-limited profile from v_start to v_end over one segment: S-curve up to the
// highest peak speed <= v_cap whose two changes fit in len, cruise, S-curve down.
void append_s_curves(MoveSink& out, double len, double v_start, double v_end, double v_cap,
                     double a, double j) {
  auto needed = [&](double v_peak) {
    return change_length(v_start, v_peak, a, j) + change_length(v_peak, v_end, a, j);
  };
  double v_peak = v_cap;
  if (needed(v_cap) > len) {
    // The needed length grows with the peak: bisect on [max(v_start, v_end), v_cap], keeping
    // the lower end (its changes fit; the cruise takes the rest, about 1e-15 of len).
    double lo = std::max(v_start, v_end), hi = v_cap;
    for (int k = 0; k < 200 && hi - lo > 1e-15 * hi; ++k) {
      const double mid = 0.5 * (lo + hi);
      (needed(mid) > len ? hi : lo) = mid;
    }
    v_peak = lo;
  }
  const double s_end = out.s + len;
  out.change(v_start, v_peak, a, j);
  const double d2 = len - needed(v_peak);
  if (d2 > 0.0 && v_peak > 0.0) {
    double v = v_peak, acc = 0.0;
    out.piece(d2 / v_peak, v, acc, 0.0);
  }
  out.change(v_peak, v_end, a, j);
  out.s = s_end;  // the next segment starts at its own arc length, not at the rounded sum
}

}  // namespace

double reachable_speed_m_s(double v0_m_s, double length_m, double a_max_m_s2,
                           std::optional<double> jerk_m_s3) {
  check_speed_inputs("planner::reachable_speed_m_s", v0_m_s, "length_m", length_m, "m", a_max_m_s2,
                     jerk_m_s3);
  return reachable(v0_m_s, length_m, a_max_m_s2, jerk_m_s3.value_or(kInf));
}

double speed_change_length_m(double v0_m_s, double v1_m_s, double a_max_m_s2,
                             std::optional<double> jerk_m_s3) {
  check_speed_inputs("planner::speed_change_length_m", v0_m_s, "v1_m_s", v1_m_s, "m/s", a_max_m_s2,
                     jerk_m_s3);
  if (!jerk_m_s3) return std::abs(v1_m_s * v1_m_s - v0_m_s * v0_m_s) / (2.0 * a_max_m_s2);
  return change_length(v0_m_s, v1_m_s, a_max_m_s2, *jerk_m_s3);
}

TimedPath time_toolpath(const Toolpath& toolpath, const FeedTiming& options) {
  constexpr const char* kWhere = "planner::time_toolpath";
  if (options.axes.size() != 2)
    fail_input(kWhere,
               "axes.size() = " + std::to_string(options.axes.size()) + " must be 2 (x and y)");
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string ax = std::string("axes[") + (i == 0 ? "0] (x)" : "1] (y)");
    require_positive(kWhere, ax + ".v_max_m_s", options.axes[i].v_max_m_s, "m/s");
    require_positive(kWhere, ax + ".a_max_m_s2", options.axes[i].a_max_m_s2, "m/s^2");
    if (options.axes[i].j_max_m_s3)
      require_positive(kWhere, ax + ".j_max_m_s3", *options.axes[i].j_max_m_s3, "m/s^3");
  }
  const bool jerk_limited = options.axes[0].j_max_m_s3.has_value();
  if (options.axes[1].j_max_m_s3.has_value() != jerk_limited)
    fail_input(kWhere, std::string("axes[") + (jerk_limited ? "1] (y)" : "0] (x)") +
                           ".j_max_m_s3 is missing: give a jerk limit for both axes or for none");
  require_positive(kWhere, "rapid_speed_m_s", options.rapid_speed_m_s, "m/s");
  require_positive(kWhere, "junction_deviation_m", options.junction_deviation_m, "m");
  require_positive(kWhere, "blend_tolerance_m", options.blend_tolerance_m, "m");
  require_in_range(kWhere, "corner_tolerance_rad", options.corner_tolerance_rad, 0.0, true,
                   3.141592653589793, false, "rad");
  if (toolpath.moves().empty()) fail_input(kWhere, "the toolpath has no move");
  const Toolpath tp =
      options.corners == CornerMode::kBlend
          ? blend_corners(toolpath, options.blend_tolerance_m, options.corner_tolerance_rad)
          : toolpath;
  const auto& mv = tp.moves();
  const std::size_t n = mv.size();
  const geometry::Path path = tp.path();
  std::vector<SegmentLimits> lim(n);
  for (std::size_t i = 0; i < n; ++i)
    lim[i] = segment_limits(
        mv[i].segment, mv[i].kind == MoveKind::kRapid ? options.rapid_speed_m_s : mv[i].feed_m_s,
        options.axes);
  const double a_min = std::min(options.axes[0].a_max_m_s2, options.axes[1].a_max_m_s2);
  // Node j is the joint before move j (node n: the end). Start, end and dwells at rest.
  std::vector<double> v(n + 1, 0.0);
  std::vector<double> dwell_s(n + 1, 0.0);
  std::vector<bool> rest(n + 1, false);
  rest[0] = rest[n] = true;
  for (const Dwell& d : tp.dwells()) {
    rest[d.before_move] = true;
    dwell_s[d.before_move] += d.duration_s;
  }
  for (std::size_t j = 1; j < n; ++j) {
    if (rest[j]) continue;
    double vj = std::min(lim[j - 1].v_m_s, lim[j].v_m_s);
    const double turn = path.turn_angle_rad(j);
    if (jerk_limited && options.corners == CornerMode::kStop) {
      // A step of curvature steps the centripetal acceleration: stop there to bound the jerk.
      const double k0 = curvature_per_m(mv[j - 1].segment), k1 = curvature_per_m(mv[j].segment);
      if (std::abs(k1 - k0) > 1e-9 * std::max(std::abs(k0), std::abs(k1))) vj = 0.0;
    }
    if (std::abs(turn) > options.corner_tolerance_rad) {
      if (options.corners != CornerMode::kJunctionDeviation) {  // kStop, kBlend's leftovers
        vj = 0.0;
      } else {
        const double c = std::cos(0.5 * turn);  // sin of half the angle between the lines
        const double vj2 = c < 1.0 ? a_min * options.junction_deviation_m * c / (1.0 - c) : 0.0;
        vj = std::min(vj, std::sqrt(std::max(0.0, vj2)));
      }
    }
    v[j] = vj;
  }
  // Forward (reachable by accelerating) and backward (able to stop in time) passes; with jerk
  // limits over S-curves from and to zero acceleration at the joints.
  for (std::size_t j = 0; j < n; ++j)
    v[j + 1] =
        std::min(v[j + 1], reachable(v[j], mv[j].segment.length_m(), lim[j].a_m_s2, lim[j].j_m_s3));
  for (std::size_t j = n; j-- > 0;)
    v[j] =
        std::min(v[j], reachable(v[j + 1], mv[j].segment.length_m(), lim[j].a_m_s2, lim[j].j_m_s3));
  std::vector<TimedMove> moves;
  // At most 3 moves per segment (7 with jerk: two S-curves of 3 pieces and a cruise) and one
  // per dwell: reserve once, TimedMove is large (it holds an optional MoveProfile).
  moves.reserve((jerk_limited ? 7 : 3) * n + tp.dwells().size() + 1);
  double t = 0.0;
  auto wait = [&](double s, double duration) {
    moves.push_back({s, 0.0, t, duration, std::nullopt, Ramp{0.0, 0.0}, std::nullopt});
    t += duration;
  };
  for (std::size_t j = 0; j < n; ++j) {
    const double s0 = path.segment_start_s_m(j);
    if (dwell_s[j] > 0.0) wait(s0, dwell_s[j]);
    MoveSink sink{moves, t, s0};
    const double len = mv[j].segment.length_m();
    if (jerk_limited) {
      append_s_curves(sink, len, v[j], v[j + 1], lim[j].v_m_s, lim[j].a_m_s2, lim[j].j_m_s3);
    } else {
      append_trapezoid(sink, len, v[j], v[j + 1], lim[j].v_m_s, lim[j].a_m_s2);
    }
  }
  if (dwell_s[n] > 0.0) wait(path.length_m(), dwell_s[n]);
  return TimedPath(path, std::move(moves));
}

std::vector<AxisPeak> peak_rates(const Trajectory& trajectory) {
  trajectory.validate("planner::peak_rates", "trajectory");
  std::vector<AxisPeak> out(trajectory.axis_count());
  const double dt = trajectory.dt_s;
  for (std::size_t a = 0; a < trajectory.axis_count(); ++a) {
    const std::vector<double>& x = trajectory.axes[a];
    for (std::size_t k = 0; k + 1 < x.size(); ++k) {
      out[a].v_m_s = std::max(out[a].v_m_s, std::abs(x[k + 1] - x[k]) / dt);
      if (k > 0)
        out[a].a_m_s2 =
            std::max(out[a].a_m_s2, std::abs(x[k + 1] - 2.0 * x[k] + x[k - 1]) / (dt * dt));
      if (k > 0 && k + 2 < x.size())
        out[a].j_m_s3 =
            std::max(out[a].j_m_s3,
                     std::abs(x[k + 2] - 3.0 * x[k + 1] + 3.0 * x[k] - x[k - 1]) / (dt * dt * dt));
    }
  }
  return out;
}

std::size_t sample_count(const TimedPath& timed, double servo_rate_hz, double hold_s) {
  constexpr const char* kWhere = "planner::sample";
  require_positive(kWhere, "servo_rate_hz", servo_rate_hz, "Hz");
  require_non_negative(kWhere, "hold_s", hold_s, "s");
  const double dt = 1.0 / servo_rate_hz;
  const double end = timed.duration_s() + hold_s;
  const auto n = static_cast<std::size_t>(std::ceil(end / dt - 1e-9)) + 1;
  if (n > 500'000'000)
    fail_input(kWhere, "the trajectory would have " + std::to_string(n) +
                           " samples; at most 500000000 (lower servo_rate_hz or shorten the path)");
  return n;
}

void sample_into(const TimedPath& timed, double servo_rate_hz, double hold_s, Trajectory& out,
                 ArcSampling arcs) {
  const std::size_t n = sample_count(timed, servo_rate_hz, hold_s);
  const double dt = 1.0 / servo_rate_hz;
  out.t0_s = 0.0;
  out.dt_s = dt;
  out.axes.resize(2);
  out.axes[0].resize(n);
  out.axes[1].resize(n);
  double* ox = out.axes[0].data();
  double* oy = out.axes[1].data();
  const geometry::Path& path = timed.path();
  const auto& segs = path.segments();
  // Constant speed (one move without a profile): the arc length grows by v dt per sample.
  const bool rotate = arcs == ArcSampling::kRotation && timed.moves().size() == 1 &&
                      !timed.moves().front().profile && !timed.moves().front().ramp &&
                      !timed.moves().front().jerk;
  const double step_s = rotate ? timed.speed_at(0.0) * dt : 0.0;
  // A cursor over the segments: the last i with start(i) <= s, as Path::locate finds it (s
  // never decreases with t), and the same local arc length, so the points equal point_at(s).
  std::size_t i = 0;
  double seg_start = 0.0;
  double next_start = segs.size() > 1 ? path.segment_start_s_m(1) : path.length_m();
  // Rotation state: the previous sample's radius vector and its segment and local arc length.
  std::size_t run = 0;  // samples since the last exact point on this arc (0: none yet)
  double prev_local = 0.0, rx = 0.0, ry = 0.0, cos_d = 1.0, sin_d = 0.0;
  std::size_t prev_seg = segs.size();
  // Constant speed: s(t) = L min(1, t / T), as arc_length_at computes it (up to rounding).
  const double length = path.length_m();
  const double inv_duration = rotate ? 1.0 / timed.duration_s() : 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    const double s = rotate ? length * std::min(1.0, t * inv_duration) : timed.arc_length_at(t);
    while (i + 1 < segs.size() && s >= next_start) {
      ++i;
      seg_start = next_start;
      next_start = i + 1 < segs.size() ? path.segment_start_s_m(i + 1) : path.length_m();
    }
    const geometry::Segment& seg = segs[i];
    const double local = std::clamp(s - seg_start, 0.0, seg.length_m());
    if (rotate && seg.is_arc()) {
      const geometry::Arc& a = seg.as_arc();
      if (prev_seg != i) {
        const double d = (a.sweep_rad > 0.0 ? 1.0 : -1.0) * step_s / a.radius_m;
        cos_d = std::cos(d);
        sin_d = std::sin(d);
        run = 0;
      }
      // A full step on the same arc since the previous sample, and not due for re-anchoring.
      const bool full_step = run > 0 && std::abs((local - prev_local) - step_s) <= 1e-9 * step_s;
      if (full_step && run < 64) {
        const double nx = cos_d * rx - sin_d * ry;
        ry = sin_d * rx + cos_d * ry;
        rx = nx;
        ++run;
      } else if (run > 0 && local == prev_local) {
        // At rest (held at the end): the same point again.
      } else {
        const geometry::Point p = seg.point_unchecked(local);
        rx = p.x() - a.center.x();
        ry = p.y() - a.center.y();
        run = 1;
      }
      ox[k] = a.center.x() + rx;
      oy[k] = a.center.y() + ry;
      prev_seg = i;
      prev_local = local;
      continue;
    }
    prev_seg = segs.size();
    const geometry::Point p = seg.point_unchecked(local);
    ox[k] = p.x();
    oy[k] = p.y();
  }
}

Trajectory sample(const TimedPath& timed, double servo_rate_hz, double hold_s) {
  Trajectory out;
  sample_into(timed, servo_rate_hz, hold_s, out);
  return out;
}

}  // namespace quell::planner
