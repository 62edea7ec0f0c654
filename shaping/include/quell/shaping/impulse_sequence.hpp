#pragma once
/// Impulse sequences (input shapers): the convolution kernels that shape commands.

#include <cstddef>
#include <vector>

namespace quell::shaping {

/// One impulse: a time in s and a dimensionless amplitude.
struct Impulse {
  double time_s = 0.0;
  double amplitude = 0.0;
};

/// A validated impulse sequence, sorted by time, with impulses at equal times merged.
///
/// Invariants: at least one impulse; every time finite and >= 0; every amplitude
/// finite and non-zero; times strictly increasing (closer than kMergeTolerance_s
/// means equal and is merged); total gain (sum of amplitudes) non-zero.
class ImpulseSequence {
 public:
  /// Times closer than this (s) are one impulse: their amplitudes are added.
  static constexpr double kMergeTolerance_s = 1e-12;

  /// The identity shaper: one impulse of amplitude 1 at t = 0.
  ImpulseSequence();
  /// Validates, sorts and merges. Throws std::invalid_argument naming the bad impulse.
  explicit ImpulseSequence(std::vector<Impulse> impulses);

  [[nodiscard]] const std::vector<Impulse>& impulses() const { return impulses_; }
  [[nodiscard]] std::size_t size() const { return impulses_.size(); }
  [[nodiscard]] const Impulse& operator[](std::size_t i) const { return impulses_[i]; }
  /// Time of the last impulse minus time of the first, s.
  [[nodiscard]] double duration_s() const;
  /// Time of the last impulse, s (the t_n of the residual-vibration formula).
  [[nodiscard]] double last_time_s() const { return impulses_.back().time_s; }
  /// Sum of amplitudes (1 for a unity-gain shaper).
  [[nodiscard]] double gain() const;
  /// Amplitude-weighted mean time sum(A t) / sum(A), s: the delay a shaper adds to a slow command.
  [[nodiscard]] double centroid_s() const;
  /// Every impulse delayed by delay_s (>= -first time, so times stay >= 0).
  [[nodiscard]] ImpulseSequence shifted(double delay_s) const;
  /// The same sequence scaled to unity gain.
  [[nodiscard]] ImpulseSequence normalized() const;

 private:
  std::vector<Impulse> impulses_;
};

/// Convolution of two sequences (times added, amplitudes multiplied, equal times merged).
/// Convolving shapers designed for different modes gives a multi-mode shaper.
ImpulseSequence convolve(const ImpulseSequence& a, const ImpulseSequence& b);

}  // namespace quell::shaping
