#pragma once
/// Vibration-tuned moves: the report's procedures for selecting v_max, a_max and jerk so that a
/// trapezoidal, S-curve or parabolic move leaves no residual vibration at a frequency f (report
/// CR-189439, "Procedures for Selecting the Parameters ...": trapezoid 1-8, S-curve 1-11,
/// parabolic 1-4), each solved exactly for the shortest move.
///
/// Every move is written in its metric times (P = 1 / f the vibration period, s):
/// - trapezoid: t1 = v/a, t2 = D/v, duration t1 + t2; shape t2 >= t1;
/// - S-curve: t0 = a/j, t1 = v/a, t2 = D/v, duration t0 + t1 + t2; shape t1 >= t0,
///   t2 >= t0 + t1;
/// - parabolic: p1 = v/a, p2 = a/j, p3' = D/v + a^3/(12 v j^2), duration t5 = p3' + p1; shape
///   p1 >= p2/2 (t1 >= 0), p3' >= p1 + p2 (slew >= 0).
/// and v <= v_max, a <= a_max, j <= jerk become bounds on products of these times. A procedure
/// makes one metric an integer (trapezoid: m1 = t1 f (procedures 1-4, 8a-c) or m2 = t2 f
/// (5-6, 8d-f); S-curve: m0 (1-2), m1 (3-6) or m2 (7-8)); for each integer the shortest move within
/// the limits has a closed form, and the tuning returns the shortest over all integers. So the
/// result is never longer than any other move within the limits whose metric the procedures set
/// to an integer (tests check this against a brute-force search).
///
/// Parabolic moves: the report's procedures 1-4 (m1 or m2 integer, and n1 or n2 integer) do not
/// cancel the vibration in general (profile.hpp, Metrics). The tuning uses the exact rule:
/// t5 f = h + 1/2 for an integer h, and n1 or n2 an integer. The duration is then (h + 1/2) P, so
/// the shortest h with a feasible move is the answer.
///
/// Corrections of the printed procedures (DIGEST-style; see docs/profiles.md):
/// - Trapezoid 2 and 6 and S-curve 2, 4 and 8 say "an integer times": a_max = n v_max f gives
///   m1 = 1/n, not an integer (likewise jerk = n a_max f, v_max = n x_f f). Read "divided by an
///   integer". Trapezoid 4 and S-curve 6 (v_max = n a_max / f) are right as printed.
/// - Trapezoid 8d-f: n_x = truncate(x_f f / v_actual) gives v1 = x_f f / n_x >= v_actual, which the
///   short move cannot reach (it stays a triangle with non-integer metrics); n_x must be rounded
///   up, as the tuning does.
///
/// Bounds (proved in tuning.cpp, checked by property tests): the tuned trapezoid and S-curve are
/// at most one period P longer than the untuned move, the parabolic at most 2 P longer.
///
/// Damping: the procedures cancel an undamped mode exactly. With damping zeta > 0 no two-impulse
/// difference cancels (|1 - exp(zeta w t)| > 0), so a damped mode keeps a residual; report it
/// with residual_vibration(tuned, f, zeta), or combine the move with a shaper for (f, zeta)
/// (procedure 7: residual_vibration(tuned, shaper, f, zeta) in vibration.hpp).

#include <cstdint>
#include <optional>
#include <string_view>

#include "quell/core/expected.hpp"
#include "quell/profiles/profile.hpp"

namespace quell::profiles {

/// The metric a tuning set to an integer (names of profile.hpp's Metrics).
enum class TunedMetric { kM0, kM1, kM2, kN1, kN2 };

/// "m0", "m1", "m2", "n1" or "n2".
std::string_view to_string(TunedMetric metric);

/// A move tuned for zero residual vibration at frequency_hz, beside the move its limits give.
struct TunedMove {
  MoveProfile untuned;  ///< MoveProfile::make(kind, distance, limits as given)
  MoveProfile tuned;    ///< MoveProfile::make(kind, distance, used)
  /// Limits that build the tuned move; each <= the given one (trapezoid: jerk empty).
  Limits used;
  double frequency_hz = 0.0;
  TunedMetric metric = TunedMetric::kM1;  ///< the metric made an integer
  std::int64_t integer = 0;               ///< its value
  /// Parabolic only: h with t5 f = h + 1/2.
  std::optional<std::int64_t> half_period_count;
  /// The report's procedure(s) this move follows, for example "trapezoid 5-6 / 8d-f".
  std::string_view procedure;
};

/// Shortest trapezoidal move of distance_m (m) with peak velocity <= v_max_m_s (m/s) and peak
/// acceleration <= a_max_m_s2 (m/s^2) whose m1 or m2 is an integer at frequency_hz (Hz): zero
/// residual vibration of an undamped mode at f. All inputs finite and > 0, else throws
/// std::invalid_argument. No solution only if the move lasts more than 1e7 periods (kMaxPeriods).
Expected<TunedMove> tune_trapezoidal(double distance_m, double v_max_m_s, double a_max_m_s2,
                                     double frequency_hz);

/// Shortest S-curve move within v_max_m_s, a_max_m_s2 and jerk_m_s3 (m/s^3) whose m0, m1 or m2 is
/// an integer at frequency_hz. Same validation and no-solution rule.
Expected<TunedMove> tune_s_curve(double distance_m, double v_max_m_s, double a_max_m_s2,
                                 double jerk_m_s3, double frequency_hz);

/// Shortest parabolic move within the limits with t5 f = h + 1/2 and n1 or n2 an integer at
/// frequency_hz. Same validation and no-solution rule.
Expected<TunedMove> tune_parabolic(double distance_m, double v_max_m_s, double a_max_m_s2,
                                   double jerk_m_s3, double frequency_hz);

/// Dispatches on kind. Throws std::invalid_argument as MoveProfile::make does (a jerk is required
/// for S-curve and parabolic moves).
Expected<TunedMove> tune(ProfileKind kind, double distance_m, const Limits& limits,
                         double frequency_hz);

/// Moves longer than this many vibration periods are not tuned (no solution): the search over
/// integers would be long, and a mode excited that rarely is better handled by a shaper.
inline constexpr double kMaxPeriods = 1e7;

}  // namespace quell::profiles
