#pragma once
/// A per-axis real-time shaper: the convolution of apply() one sample at a time, for a shaper
/// whose impulses lie on the controller's sample grid (integer sample delays).
///
/// The filter keeps the last max_delay + 1 inputs in a ring buffer sized at construction (a power
/// of two, so indexing is a mask); each sample costs one multiply-add per impulse and nothing is
/// allocated after construction. Fitting impulses that lie between samples onto the grid is the
/// digital-shaper design's job; this filter refuses such sequences instead of rounding them.

#include <cstddef>
#include <span>
#include <vector>

#include "quell/shaping/impulse_sequence.hpp"

namespace quell::shaping {

/// One impulse of a digital shaper: a delay in whole samples and an amplitude.
struct DigitalTap {
  std::size_t delay_samples = 0;
  double amplitude = 0.0;
};

class StreamingShaper {
 public:
  /// Largest delay accepted, samples (the ring buffer then holds 2^24 doubles, 128 MiB).
  static constexpr std::size_t kMaxDelaySamples = (std::size_t{1} << 24) - 1;
  /// How far (s) an impulse time may lie from the sample grid and still count as on it: the
  /// representation error of t = k dt in binary, not a rounding of the design.
  static constexpr double kGridTolerance_s = 1e-9;

  /// From taps with integer delays (any order; equal delays are added). Throws
  /// std::invalid_argument if taps is empty, an amplitude is not finite, or a delay exceeds
  /// kMaxDelaySamples.
  explicit StreamingShaper(std::span<const DigitalTap> taps);

  /// From an impulse sequence on a grid of sample period dt_s (s, finite and > 0). Every impulse
  /// time must be within kGridTolerance_s of an integer multiple of dt_s; otherwise throws
  /// std::invalid_argument naming the impulse, its time, the nearest grid time and the rule
  /// (use a digital shaper design to place impulses on the grid).
  StreamingShaper(const ImpulseSequence& shaper, double dt_s);

  /// Puts the filter at rest at `value` (every past input equal to it): the output is then
  /// gain() * value until the input changes. The state after construction is reset(0).
  void reset(double value = 0.0);

  /// Takes one input sample and returns one output sample, out = sum A_i u[k - d_i].
  double step(double input) {
    const std::size_t head = head_;
    buffer_[head] = input;
    double out = 0.0;
    for (const DigitalTap& tap : taps_)
      out += tap.amplitude * buffer_[(head - tap.delay_samples) & mask_];
    head_ = (head + 1) & mask_;
    last_input_ = input;
    return out;
  }

  /// Filters a block: out[k] = step(in[k]). in and out must have the same size (they may be the
  /// same span); throws std::invalid_argument otherwise.
  void process(std::span<const double> in, std::span<double> out);

  /// Writes the next out.size() samples with the input held at its last value: after
  /// tail_samples() of them the output has settled at gain() * last input (the end of apply()'s
  /// output). The filter state advances as if those inputs had been given.
  void flush(std::span<double> out);

  /// Samples by which the shaped command outlasts its input: the largest delay.
  [[nodiscard]] std::size_t tail_samples() const { return max_delay_; }
  /// Sum of the amplitudes.
  [[nodiscard]] double gain() const;
  /// The merged taps, sorted by delay.
  [[nodiscard]] std::span<const DigitalTap> taps() const { return taps_; }

 private:
  void build(std::vector<DigitalTap> taps);

  std::vector<DigitalTap> taps_;
  std::vector<double> buffer_;
  std::size_t mask_ = 0;
  std::size_t head_ = 0;
  std::size_t max_delay_ = 0;
  double last_input_ = 0.0;
};

}  // namespace quell::shaping
