#include "quell/planner/timing.hpp"

#include <algorithm>
#include <cmath>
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
  if (m.profile) {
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
    moves.push_back({0.0, path.length_m(), 0.0, path.length_m() / cs->speed_m_s, std::nullopt});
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
    moves.push_back({breaks[b], len, t, p.duration_s(), p});
    t += p.duration_s();
  }
  return TimedPath(path, std::move(moves));
}

Trajectory sample(const TimedPath& timed, double servo_rate_hz, double hold_s) {
  constexpr const char* kWhere = "planner::sample";
  require_positive(kWhere, "servo_rate_hz", servo_rate_hz, "Hz");
  require_non_negative(kWhere, "hold_s", hold_s, "s");
  const double dt = 1.0 / servo_rate_hz;
  const double end = timed.duration_s() + hold_s;
  const auto n = static_cast<std::size_t>(std::ceil(end / dt - 1e-9)) + 1;
  if (n > 500'000'000)
    fail_input(kWhere, "the trajectory would have " + std::to_string(n) +
                           " samples; at most 500000000 (lower servo_rate_hz or shorten the path)");
  Trajectory out{0.0, dt, {std::vector<double>(n), std::vector<double>(n)}};
  for (std::size_t k = 0; k < n; ++k) {
    const geometry::Point p = timed.point_at(static_cast<double>(k) * dt);
    out.axes[0][k] = p.x();
    out.axes[1][k] = p.y();
  }
  return out;
}

}  // namespace quell::planner
