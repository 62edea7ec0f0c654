#include "quell/shaping/streaming.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <string>

#include "quell/core/validate.hpp"

namespace quell::shaping {

namespace {

constexpr std::string_view kWhere = "shaping::StreamingShaper";

std::vector<DigitalTap> taps_on_grid(const ImpulseSequence& shaper, double dt_s) {
  require_positive(kWhere, "dt_s", dt_s, "s");
  std::vector<DigitalTap> taps;
  taps.reserve(shaper.size());
  for (std::size_t i = 0; i < shaper.size(); ++i) {
    const double t = shaper[i].time_s;
    const double steps = std::round(t / dt_s);
    const double grid_t = steps * dt_s;
    if (!(std::abs(t - grid_t) <= StreamingShaper::kGridTolerance_s)) {
      fail_input(kWhere, "impulse " + std::to_string(i) + " at time_s = " + format_number(t) +
                             " s is not on the sample grid of dt_s = " + format_number(dt_s) +
                             " s (nearest grid time " + format_number(grid_t) +
                             " s); impulse times must be integer multiples of dt_s within " +
                             format_number(StreamingShaper::kGridTolerance_s) +
                             " s: design a digital shaper for this sample period");
    }
    if (steps > static_cast<double>(StreamingShaper::kMaxDelaySamples)) {
      fail_input(kWhere, "impulse " + std::to_string(i) + " at time_s = " + format_number(t) +
                             " s is " + format_number(steps) +
                             " samples of dt_s = " + format_number(dt_s) + " s; at most " +
                             std::to_string(StreamingShaper::kMaxDelaySamples) +
                             " samples are supported");
    }
    taps.push_back({static_cast<std::size_t>(steps), shaper[i].amplitude});
  }
  return taps;
}

}  // namespace

StreamingShaper::StreamingShaper(std::span<const DigitalTap> taps) {
  build(std::vector<DigitalTap>(taps.begin(), taps.end()));
}

StreamingShaper::StreamingShaper(const ImpulseSequence& shaper, double dt_s) {
  build(taps_on_grid(shaper, dt_s));
}

void StreamingShaper::build(std::vector<DigitalTap> taps) {
  if (taps.empty()) fail_input(kWhere, "taps is empty; a shaper needs at least one impulse");
  for (std::size_t i = 0; i < taps.size(); ++i) {
    require_finite(kWhere, "taps[" + std::to_string(i) + "].amplitude", taps[i].amplitude);
    if (taps[i].delay_samples > kMaxDelaySamples)
      fail_input(kWhere, "taps[" + std::to_string(i) +
                             "].delay_samples = " + std::to_string(taps[i].delay_samples) +
                             " must be <= " + std::to_string(kMaxDelaySamples));
  }
  std::sort(taps.begin(), taps.end(), [](const DigitalTap& a, const DigitalTap& b) {
    return a.delay_samples < b.delay_samples;
  });
  taps_.clear();
  for (const DigitalTap& t : taps) {
    if (!taps_.empty() && taps_.back().delay_samples == t.delay_samples) {
      taps_.back().amplitude += t.amplitude;
    } else {
      taps_.push_back(t);
    }
  }
  max_delay_ = taps_.back().delay_samples;
  const std::size_t size = std::bit_ceil(max_delay_ + 1);
  buffer_.assign(size, 0.0);
  mask_ = size - 1;
  reset(0.0);
}

void StreamingShaper::reset(double value) {
  std::fill(buffer_.begin(), buffer_.end(), value);
  head_ = 0;
  last_input_ = value;
}

void StreamingShaper::process(std::span<const double> in, std::span<double> out) {
  if (in.size() != out.size())
    fail_input("shaping::StreamingShaper::process",
               "in has " + std::to_string(in.size()) + " samples but out has " +
                   std::to_string(out.size()) + "; they must be equal");
  for (std::size_t k = 0; k < in.size(); ++k) out[k] = step(in[k]);
}

void StreamingShaper::flush(std::span<double> out) {
  const double hold = last_input_;
  for (double& y : out) y = step(hold);
}

double StreamingShaper::gain() const {
  double g = 0.0;
  for (const DigitalTap& t : taps_) g += t.amplitude;
  return g;
}

}  // namespace quell::shaping
