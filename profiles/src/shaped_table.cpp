#include "quell/profiles/shaped_table.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "quell/core/validate.hpp"

namespace quell::profiles {

namespace {

constexpr const char* kWhere = "profiles::ShapedTrapezoidTable";
constexpr double kOne = static_cast<double>(std::int64_t{1} << ShapedTrapezoidTable::kFractionBits);
constexpr std::size_t kMaxImpulses = 64;
constexpr double kMaxShaperSteps = 1 << 20;

/// Smallest integer >= x for x > 0 (x is a ratio of limits, not a rounded design value).
std::int64_t ceil_pos(double x) {
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(x)));
}

}  // namespace

ShapedTrapezoidTable::ShapedTrapezoidTable(std::int64_t start_counts, std::int64_t distance_counts,
                                           double v_max, double a_max,
                                           const shaping::ImpulseSequence& shaper)
    : start_(start_counts), distance_(distance_counts) {
  if (distance_counts == 0 || distance_counts > kMaxDistanceCounts ||
      distance_counts < -kMaxDistanceCounts)
    fail_input(kWhere, "distance_counts = " + std::to_string(distance_counts) +
                           " must be non-zero with magnitude <= 2^30");
  require_positive(kWhere, "v_max", v_max, "counts/step");
  require_positive(kWhere, "a_max", a_max, "counts/step^2");
  if (shaper.size() > kMaxImpulses)
    fail_input(kWhere, "the shaper has " + std::to_string(shaper.size()) +
                           " impulses; at most 64 are supported");
  if (std::abs(shaper.gain() - 1.0) > 1e-9)
    fail_input(kWhere,
               "the shaper's gain = " + format_number(shaper.gain()) + " must be 1 (within 1e-9)");
  double abs_sum = 0.0;
  for (std::size_t k = 0; k < shaper.size(); ++k) {
    const double t = shaper[k].time_s;  // in steps
    const double steps = std::round(t);
    if (!(std::abs(t - steps) <= 1e-9) || steps > kMaxShaperSteps)
      fail_input(kWhere, "impulse " + std::to_string(k) + " at " + format_number(t) +
                             " steps must lie on an integer step within 1e-9, at most 2^20");
    time_.push_back(static_cast<int>(steps));
    abs_sum += std::abs(shaper[k].amplitude);
  }
  if (!(abs_sum < 4.0))
    fail_input(kWhere, "the shaper's sum of |amplitude| = " + format_number(abs_sum) +
                           " must be < 4 (overflow range)");
  shaper_steps_ = time_.back();

  // Listing: A = vmax / amax + 1, B = dx / vmax + 1 (here rounded up), a triangle when A > B.
  const double d = std::abs(static_cast<double>(distance_counts));
  std::int64_t a_steps = ceil_pos(v_max / a_max);
  std::int64_t b_steps = ceil_pos(d / v_max);
  if (a_steps > b_steps) a_steps = b_steps = ceil_pos(std::sqrt(d / a_max));
  if (a_steps * b_steps > kMaxStepsSquared)
    fail_input(kWhere, "the move needs A = " + std::to_string(a_steps) +
                           " and B = " + std::to_string(b_steps) + " steps; A B must be <= 2^28");
  a_steps_ = static_cast<int>(a_steps);
  b_steps_ = static_cast<int>(b_steps);
  a_ = static_cast<double>(distance_counts) / static_cast<double>(a_steps * b_steps);

  // The table: jerk_k = A_k a in Q30, the rounding remainder on the largest entry so that the
  // entries sum to round(a 2^30) exactly (the move then ends within 1/8 count of D).
  const double a_q30 = a_ * kOne;
  std::int64_t sum = 0;
  std::size_t largest = 0;
  for (std::size_t k = 0; k < shaper.size(); ++k) {
    jerk_.push_back(std::llround(shaper[k].amplitude * a_q30));
    sum += jerk_.back();
    if (std::abs(shaper[k].amplitude) > std::abs(shaper[largest].amplitude)) largest = k;
  }
  jerk_[largest] += std::llround(a_q30) - sum;
}

std::int64_t ShapedTrapezoidTable::step() {
  const std::size_t n = time_.size();
  if (i_ < total_steps()) {
    const int i = i_;
    if (ai_ < n && i == time_[ai_]) acc_ += jerk_[ai_++];
    if (bi_ < n && i == a_steps_ + time_[bi_]) acc_ -= jerk_[bi_++];
    if (ci_ < n && i == b_steps_ + time_[ci_]) acc_ -= jerk_[ci_++];
    if (di_ < n && i == a_steps_ + b_steps_ + time_[di_]) acc_ += jerk_[di_++];
    vel_ += acc_;
    pos_ += vel_;
    ++i_;
  }
  // Round to the nearest count (ties away from zero).
  const std::int64_t half = std::int64_t{1} << (kFractionBits - 1);
  const std::int64_t whole =
      pos_ >= 0 ? (pos_ + half) >> kFractionBits : -((-pos_ + half) >> kFractionBits);
  return start_ + whole;
}

void ShapedTrapezoidTable::stop() {
  a_steps_ = std::min(a_steps_, i_);
  b_steps_ = std::min(b_steps_, i_);
}

std::int64_t ShapedTrapezoidTable::end_counts() const {
  return start_ + std::llround(a_ * a_steps_ * b_steps_);
}

}  // namespace quell::profiles
