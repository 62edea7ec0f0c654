#pragma once
/// Convolution of a uniformly sampled command with an impulse sequence.

#include "quell/core/signal.hpp"
#include "quell/shaping/impulse_sequence.hpp"

namespace quell::shaping {

/// Shapes a command: out(t_k) = sum_i A_i u(t_k - t_i), on the command's own time grid.
///
/// Exact for impulse times between samples: u is interpolated linearly between its
/// samples (impulses are never rounded to the grid), held at its first value before the
/// record and at its last value after it (a command at rest outside its record). The
/// output is extended by ceil(last impulse time / dt) samples so the shaped command
/// reaches its final value. A sequence whose gain is not 1 scales the final value;
/// nothing is normalised. Cost O(samples x impulses); no allocation beyond the output.
/// Throws std::invalid_argument if the command is invalid (see Signal::validate).
Signal apply(const ImpulseSequence& shaper, const Signal& command);

}  // namespace quell::shaping
