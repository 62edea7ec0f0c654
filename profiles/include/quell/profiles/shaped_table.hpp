#pragma once
/// A shaped trapezoidal move in integer fixed point, table driven, as the report's LM628/629
/// listing does it ("Implementing Look-up Table for Shaped Trapezoidal Profiles on an LM628/629",
/// report lines ~1137-1390): the trapezoid's acceleration is four steps (start, end of
/// acceleration, start of deceleration, end), each step is shaped by a digital shaper, so the
/// shaped acceleration changes by table entries jerk[k] = amplitude[k] * a at time[k] after each of
/// the four events; velocity and position are running sums. Per command step: four compares, at
/// most four additions to the acceleration, two additions; no multiplication, no allocation.
///
/// Units: position in encoder counts, time in command steps, velocity counts/step, acceleration
/// counts/step^2. Internally acceleration, velocity and position carry kFractionBits fractional
/// bits (Q30; the listing's Q16 amplitudes and Q12 positions are too coarse to stay within one
/// count of the floating-point profile for long moves).
///
/// Discretisation (as the listing): the unshaped acceleration is a for steps [0, A), 0, -a for
/// [B, A + B), with A = ceil(v_max / a_max), B = ceil(D / v_max) and, when A > B (the short move:
/// a triangle), A = B = ceil(sqrt(D / a_max)); a = D / (A B), so the unshaped move covers D
/// exactly. Per step: acc += table changes due at this step, vel += acc, pos += vel.
///
/// Emergency stop (report "Shaping During Emergency Situations"): stop() at step i moves the end
/// of acceleration to min(A, i) and the start of deceleration to min(B, i): the axis decelerates
/// at once, shaped, so it stops without vibration a little beyond where it was (the distance is
/// not D any more).
///
/// Ranges (overflow-safe, checked at construction): 1 <= |D| <= 2^30 counts, A B <= 2^28 steps^2,
/// a shaper of at most 64 impulses within 2^20 steps whose partial sums of |amplitude| stay below
/// 4. Then every intermediate value stays below 2^62 in magnitude and the position command is
/// within one count of the same move in floating point (tests/profiles/test_shaped_table.cpp).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "quell/shaping/impulse_sequence.hpp"

namespace quell::profiles {

class ShapedTrapezoidTable {
 public:
  static constexpr int kFractionBits = 30;
  static constexpr std::int64_t kMaxDistanceCounts = std::int64_t{1} << 30;
  static constexpr std::int64_t kMaxStepsSquared = std::int64_t{1} << 28;

  /// A move of distance_counts (non-zero, |D| <= 2^30; negative moves backwards) from
  /// start_counts, within v_max (counts/step, > 0) and a_max (counts/step^2, > 0), shaped by
  /// `shaper` whose impulse times must be integer steps (step period 1: times in steps, within
  /// 1e-9) and whose gain is 1 (within 1e-9). Throws std::invalid_argument naming the value and
  /// the rule, including a range above.
  ShapedTrapezoidTable(std::int64_t start_counts, std::int64_t distance_counts, double v_max,
                       double a_max, const shaping::ImpulseSequence& shaper);

  /// The position command for the next step, counts (rounded to nearest); advances one step.
  /// After total_steps() steps it stays at the end position.
  std::int64_t step();

  /// Emergency stop at the current step (see the file comment). Idempotent.
  void stop();

  [[nodiscard]] int acceleration_steps() const { return a_steps_; }  ///< A (after any stop)
  [[nodiscard]] int deceleration_start() const { return b_steps_; }  ///< B (after any stop)
  [[nodiscard]] int total_steps() const { return a_steps_ + b_steps_ + shaper_steps_; }
  /// The unshaped acceleration a = D / (A B) as planned, counts/step^2.
  [[nodiscard]] double acceleration() const { return a_; }
  /// The step count so far.
  [[nodiscard]] int step_index() const { return i_; }
  /// Where the move ends, counts: start + D, or after stop() start + a A B.
  [[nodiscard]] std::int64_t end_counts() const;
  [[nodiscard]] bool done() const { return i_ >= total_steps(); }
  /// The table: shaper times (steps) and acceleration changes amplitude * a (Q30 counts/step^2,
  /// summing exactly to a in Q30 so the move ends exactly).
  [[nodiscard]] const std::vector<int>& table_times() const { return time_; }
  [[nodiscard]] const std::vector<std::int64_t>& table_jerk_q30() const { return jerk_; }

 private:
  std::int64_t start_ = 0;
  std::int64_t distance_ = 0;
  double a_ = 0.0;
  int a_steps_ = 0, b_steps_ = 0, shaper_steps_ = 0;
  std::vector<int> time_;                     // shaper times, steps
  std::vector<std::int64_t> jerk_;            // Q30 counts/step^2 changes
  std::int64_t acc_ = 0, vel_ = 0, pos_ = 0;  // Q30
  std::size_t ai_ = 0, bi_ = 0, ci_ = 0, di_ = 0;
  int i_ = 0;
};

}  // namespace quell::profiles
