#include "quell/profiles/tuning.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "quell/core/validate.hpp"

namespace quell::profiles {

namespace {

constexpr double kRel = 1e-12;  // rounding slack of the closed forms, relative
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Smallest integer >= x, forgiving x a relative 1e-12 above an integer (rounding of x).
std::int64_t ceil_int(double x) {
  return static_cast<std::int64_t>(std::ceil(x - kRel * std::max(1.0, std::abs(x))));
}

/// A validated tuning problem: the limits, the untuned move and the period.
struct Problem {
  MoveProfile untuned;
  double x = 0.0;       // distance, m
  double big_v = 0.0;   // v_max, m/s
  double big_a = 0.0;   // a_max, m/s^2
  double big_j = 0.0;   // jerk, m/s^3 (0 for a trapezoid)
  double period = 0.0;  // P = 1 / f, s
  double gamma = 0.0;   // D / v_max, the shortest t2 (s)
};

Expected<Problem> set_up(std::string_view where, ProfileKind kind, double distance_m,
                         double v_max_m_s, double a_max_m_s2, std::optional<double> jerk_m_s3,
                         double frequency_hz) {
  require_positive(where, "distance_m", distance_m, "m");
  require_positive(where, "v_max_m_s", v_max_m_s, "m/s");
  require_positive(where, "a_max_m_s2", a_max_m_s2, "m/s^2");
  if (jerk_m_s3) require_positive(where, "jerk_m_s3", *jerk_m_s3, "m/s^3");
  require_positive(where, "frequency_hz", frequency_hz, "Hz");
  Problem pr{MoveProfile::make(kind, distance_m, {v_max_m_s, a_max_m_s2, jerk_m_s3}),
             distance_m,
             v_max_m_s,
             a_max_m_s2,
             jerk_m_s3.value_or(0.0),
             1.0 / frequency_hz,
             distance_m / v_max_m_s};
  const double periods = pr.untuned.duration_s() * frequency_hz;
  if (periods > kMaxPeriods)
    return no_solution("the untuned move lasts " + format_number(periods) +
                       " vibration periods, more than the " + format_number(kMaxPeriods) +
                       " the tuning searches");
  return pr;
}

/// The best choice so far in metric times (s).
struct Choice {
  double duration_s = kInf;
  double t0 = 0.0, t1 = 0.0, t2 = 0.0;  // trapezoid/S-curve metric times, s
  TunedMetric metric = TunedMetric::kM1;
  std::int64_t integer = 0;
  void offer(double t0_s, double t1_s, double t2_s, TunedMetric m, std::int64_t n) {
    const double total = t0_s + t1_s + t2_s;
    if (total < duration_s) *this = {total, t0_s, t1_s, t2_s, m, n};
  }
};

}  // namespace

std::string_view to_string(TunedMetric metric) {
  switch (metric) {
    case TunedMetric::kM0:
      return "m0";
    case TunedMetric::kM1:
      return "m1";
    case TunedMetric::kM2:
      return "m2";
    case TunedMetric::kN1:
      return "n1";
    case TunedMetric::kN2:
      return "n2";
  }
  return "unknown";
}

// Trapezoid: t1 = v/a, t2 = D/v, so v = D/t2 <= V is t2 >= D/V, a = D/(t1 t2) <= A is
// t1 t2 >= D/A, and the shape (a full or triangular profile) is t2 >= t1.
// - m2 = k (t2 = kP): the duration D/(A t2) + t2 grows with t2 wherever t2 >= t1, so the smallest
//   k with t2 >= max(D/V, sqrt(D/A)) is best (a = A).
// - m1 = n (t1 = nP): t2 = max(D/V, D/(A t1), t1); scanned over n while 2 n P (a lower bound of
//   t1 + t2) is below the best duration.
// Bound: k = ceil(t2u f) of the untuned move (t2u >= max(D/V, sqrt(D/A)) in both of its cases)
// keeps a = A and gives at most t1u + t2u + P.
Expected<TunedMove> tune_trapezoidal(double distance_m, double v_max_m_s, double a_max_m_s2,
                                     double frequency_hz) {
  constexpr std::string_view kWhere = "profiles::tune_trapezoidal";
  const auto pr = set_up(kWhere, ProfileKind::kTrapezoidal, distance_m, v_max_m_s, a_max_m_s2,
                         std::nullopt, frequency_hz);
  if (!pr) return tl::unexpected(pr.error());
  const auto& [untuned, x, big_v, big_a, big_j, period, gamma] = *pr;
  Choice best;
  const std::int64_t k =
      std::max<std::int64_t>(1, ceil_int(std::max(gamma, std::sqrt(x / big_a)) * frequency_hz));
  const double t2k = static_cast<double>(k) * period;
  best.offer(0.0, x / (big_a * t2k), t2k, TunedMetric::kM2, k);
  for (std::int64_t n = 1; 2.0 * static_cast<double>(n) * period < best.duration_s; ++n) {
    const double t1 = static_cast<double>(n) * period;
    best.offer(0.0, t1, std::max({gamma, x / (big_a * t1), t1}), TunedMetric::kM1, n);
  }
  const double v = std::min(x / best.t2, big_v);
  const double a = std::min(x / (best.t1 * best.t2), big_a);
  const bool short_move = untuned.move_case() != MoveCase::kFull;
  std::string_view procedure;
  if (best.metric == TunedMetric::kM2) {
    procedure = short_move ? "trapezoid 8d-f (n_x rounded up): v_max = x_f f / n_x"
                           : "trapezoid 5-6: v_max = x_f f / k";
  } else if (a == big_a) {
    procedure =
        short_move ? "trapezoid 8a-c: v_max = a_max n_v / f" : "trapezoid 3-4: v_max = n a_max / f";
  } else {
    procedure = "trapezoid 1-2: a_max = v_max f / n";
  }
  return TunedMove{untuned,
                   MoveProfile::trapezoidal(x, v, a),
                   Limits{v, a, std::nullopt},
                   frequency_hz,
                   best.metric,
                   best.integer,
                   std::nullopt,
                   procedure};
}

// S-curve: t0 = a/j, t1 = v/a, t2 = D/v; limits t2 >= D/V, t1 t2 >= D/A, t0 t1 t2 >= D/J; shape
// t1 >= t0 and t2 >= t0 + t1.
// - m2 = k (t2 = kP): the shortest t0 + t1 is t1 = max(D/(A t2), sqrt(D/(J t2))), t0 = D/(J t2 t1);
//   feasible when t0 + t1 <= t2, which holds for all k above a threshold, and the duration grows
//   with k on the feasible set (its stationary points have t2 = t1), so the smallest feasible k
//   (bisection) is best.
// - m1 = n (t1 = nP): t2 = max(D/V, D/(A t1), b/t1, (t1 + sqrt(t1^2 + 4b))/2), t0 = b/t2 with
//   b = D/(J t1) (the duration grows with t2 there); scanned while 2 n P < best.
// - m0 = n (t0 = nP): with c = max(D/A, D/(J t0)) the duration t0 + t1 + max(D/V, c/t1, t0 + t1)
//   is convex in t1 >= t0; its minimum is at t0, sqrt(c) or a breakpoint; scanned while
//   4 n P < best.
// Bound: k = ceil(t2u f) with the untuned t0u, t1u is feasible, so the result is <= T_u + P.
Expected<TunedMove> tune_s_curve(double distance_m, double v_max_m_s, double a_max_m_s2,
                                 double jerk_m_s3, double frequency_hz) {
  constexpr std::string_view kWhere = "profiles::tune_s_curve";
  const auto pr = set_up(kWhere, ProfileKind::kSCurve, distance_m, v_max_m_s, a_max_m_s2, jerk_m_s3,
                         frequency_hz);
  if (!pr) return tl::unexpected(pr.error());
  const auto& [untuned, x, big_v, big_a, big_j, period, gamma] = *pr;
  Choice best;

  // m2 = k.
  const auto inner = [&](std::int64_t kk, double& t0, double& t1) {
    const double t2 = static_cast<double>(kk) * period;
    const double beta = x / (big_j * t2);
    t1 = std::max(x / (big_a * t2), std::sqrt(beta));
    t0 = beta / t1;
    return t0 + t1 <= t2 * (1.0 + kRel);
  };
  double t0 = 0.0, t1 = 0.0;
  std::int64_t lo = std::max<std::int64_t>(1, ceil_int(gamma * frequency_hz));
  std::int64_t hi = std::max(lo, ceil_int(untuned.event_times()[2].time_s * frequency_hz));
  while (!inner(hi, t0, t1)) hi *= 2;  // the untuned t2 is feasible; doubling guards rounding
  if (inner(lo, t0, t1)) {
    hi = lo;
  } else {
    while (hi - lo > 1) {
      const std::int64_t mid = lo + (hi - lo) / 2;
      (inner(mid, t0, t1) ? hi : lo) = mid;
    }
  }
  inner(hi, t0, t1);
  best.offer(t0, t1, static_cast<double>(hi) * period, TunedMetric::kM2, hi);

  // m1 = n.
  for (std::int64_t n = 1; 2.0 * static_cast<double>(n) * period < best.duration_s; ++n) {
    const double t1n = static_cast<double>(n) * period;
    const double b = x / (big_j * t1n);
    const double t2 =
        std::max({gamma, x / (big_a * t1n), b / t1n, 0.5 * (t1n + std::sqrt(t1n * t1n + 4.0 * b))});
    best.offer(b / t2, t1n, t2, TunedMetric::kM1, n);
  }

  // m0 = n.
  for (std::int64_t n = 1; 4.0 * static_cast<double>(n) * period < best.duration_s; ++n) {
    const double t0n = static_cast<double>(n) * period;
    const double c = std::max(x / big_a, x / (big_j * t0n));
    for (double cand : {t0n, std::sqrt(c), c / gamma, 0.5 * (std::sqrt(t0n * t0n + 4.0 * c) - t0n),
                        gamma - t0n}) {
      const double t1c = std::max(t0n, cand);
      best.offer(t0n, t1c, std::max({gamma, c / t1c, t0n + t1c}), TunedMetric::kM0, n);
    }
  }

  const double v = std::min(x / best.t2, big_v);
  const double a = std::min(x / (best.t1 * best.t2), big_a);
  const double j = std::min(a / best.t0, big_j);
  std::string_view procedure;
  switch (best.metric) {
    case TunedMetric::kM0:
      procedure = "s-curve 1-2: jerk = a_max f / n";
      break;
    case TunedMetric::kM1:
      procedure = "s-curve 3-6 (and 11): v_max / a_max = n / f";
      break;
    default:
      procedure = "s-curve 7-8: v_max = x_f f / k";
      break;
  }
  return TunedMove{untuned,         MoveProfile::s_curve(x, v, a, j),
                   Limits{v, a, j}, frequency_hz,
                   best.metric,     best.integer,
                   std::nullopt,    procedure};
}

// Parabolic: with P = 1/f the duration is t5 = (h + 1/2) P, so the h are tried in increasing
// order from the untuned duration (see below).
// For each h:
// - n2 = p2 f integer: p2 = n2 P, j <= J is a <= J p2; with t5 fixed, v <= V and a <= A are
//   quadratic inequalities in p1 (p1 D(p1) and D(p1) = t5 - p1 - p2^2/(12 p1)), intersected with
//   the shape bounds p2/2 <= p1 <= (t5 - p2)/2; the midpoint of the interval is used.
// - n1 integer: t5 - 2 p1 = p3' - p1 = (n1 + 1/2) P, so p1 = (h - n1) P / 2 and p3' = t5 - p1; v
//   and a bound p2 from above, j (decreasing in p2) from below; the midpoint is used.
// Bound: from the untuned move, p1 rounded up to a multiple of P/2, n1 = ceil((p3u' - p1u) f - 1/2)
// and p2 = p2u stay within every limit and shape bound, at most P/2 + P + P/2 = 2 P longer.
Expected<TunedMove> tune_parabolic(double distance_m, double v_max_m_s, double a_max_m_s2,
                                   double jerk_m_s3, double frequency_hz) {
  constexpr std::string_view kWhere = "profiles::tune_parabolic";
  const auto pr = set_up(kWhere, ProfileKind::kParabolic, distance_m, v_max_m_s, a_max_m_s2,
                         jerk_m_s3, frequency_hz);
  if (!pr) return tl::unexpected(pr.error());
  const auto& [untuned, x, big_v, big_a, big_j, period, gamma] = *pr;
  // Start at the untuned duration: no parabolic move within the limits is shorter (checked on
  // 10^6 random limit choices below the given ones, tests/profiles brute force from h = 0; not
  // proved), so at most about 3 values of h are tried.
  const auto h_lo = std::max<std::int64_t>(
      0, static_cast<std::int64_t>(std::floor(untuned.duration_s() * frequency_hz - 0.5)) - 1);
  const std::int64_t h_hi = ceil_int((untuned.duration_s() + 2.0 * period) * frequency_hz) + 1;
  for (std::int64_t h = h_lo; h <= h_hi; ++h) {
    const double t5 = (static_cast<double>(h) + 0.5) * period;
    double p1 = 0.0, p2 = 0.0;
    TunedMetric metric = TunedMetric::kN2;
    std::int64_t integer = 0;
    bool found = false;
    for (std::int64_t n2 = 1; !found && 2.0 * static_cast<double>(n2) * period <= t5; ++n2) {
      p2 = static_cast<double>(n2) * period;
      const double a_eff = std::min(big_a, big_j * p2);
      double lo = 0.5 * p2, hi = 0.5 * (t5 - p2);
      const double b = t5 - gamma;  // v: p1^2 - b p1 + p2^2/12 <= 0
      const double disc_v = b * b - p2 * p2 / 3.0;
      const double disc_a = t5 * t5 - 4.0 * (p2 * p2 / 12.0 + x / a_eff);  // a: p1 D(p1) >= x/a
      if (b <= 0.0 || disc_v < 0.0 || disc_a < 0.0) continue;
      lo = std::max({lo, 0.5 * (b - std::sqrt(disc_v)), 0.5 * (t5 - std::sqrt(disc_a))});
      hi = std::min({hi, 0.5 * (b + std::sqrt(disc_v)), 0.5 * (t5 + std::sqrt(disc_a))});
      if (lo > hi) continue;
      p1 = 0.5 * (lo + hi);
      metric = TunedMetric::kN2;
      integer = n2;
      found = true;
    }
    for (std::int64_t n1 = 0; !found && n1 < h; ++n1) {
      p1 = 0.5 * static_cast<double>(h - n1) * period;
      const double q = t5 - p1;
      const double need = std::max(gamma, x / (big_a * p1));  // q - p2^2/(12 p1) >= need
      if (q <= need) continue;
      const double p2_max = std::min(
          {2.0 * p1, (static_cast<double>(n1) + 0.5) * period, std::sqrt(12.0 * p1 * (q - need))});
      const auto g = [&](double s) { return s * (q - s * s / (12.0 * p1)); };  // increasing
      const double target = x / (big_j * p1);                                  // j <= J
      if (g(p2_max) < target) continue;
      double s_lo = 0.0, s_hi = p2_max;
      for (int it = 0; it < 200 && s_hi - s_lo > kRel * p2_max; ++it) {
        const double mid = 0.5 * (s_lo + s_hi);
        (g(mid) >= target ? s_hi : s_lo) = mid;
      }
      p2 = 0.5 * (s_hi + p2_max);
      metric = TunedMetric::kN1;
      integer = n1;
      found = true;
    }
    if (!found) continue;
    const double q = t5 - p1;
    const double v = std::min(x / (q - p2 * p2 / (12.0 * p1)), big_v);
    const double a = std::min(v / p1, big_a);
    const double j = std::min(a / p2, big_j);
    return TunedMove{untuned,
                     MoveProfile::parabolic(x, v, a, j),
                     Limits{v, a, j},
                     frequency_hz,
                     metric,
                     integer,
                     h,
                     metric == TunedMetric::kN2
                         ? "parabolic 2/4 corrected: n2 = p2 f integer, t5 f = h + 1/2"
                         : "parabolic 1/3 corrected: n1 integer, t5 f = h + 1/2"};
  }
  return no_solution(
      "no parabolic move within the limits has t5 f = h + 1/2 for h <= " + std::to_string(h_hi) +
      " (the untuned move lasts " + format_number(untuned.duration_s()) + " s)");
}

Expected<TunedMove> tune(ProfileKind kind, double distance_m, const Limits& limits,
                         double frequency_hz) {
  // MoveProfile::make validates the limits and requires the jerk where the kind needs it.
  (void)MoveProfile::make(kind, distance_m, limits);
  switch (kind) {
    case ProfileKind::kTrapezoidal:
      return tune_trapezoidal(distance_m, limits.v_max_m_s, limits.a_max_m_s2, frequency_hz);
    case ProfileKind::kSCurve:
      return tune_s_curve(distance_m, limits.v_max_m_s, limits.a_max_m_s2, *limits.jerk_m_s3,
                          frequency_hz);
    case ProfileKind::kParabolic:
      break;
  }
  return tune_parabolic(distance_m, limits.v_max_m_s, limits.a_max_m_s2, *limits.jerk_m_s3,
                        frequency_hz);
}

}  // namespace quell::profiles
