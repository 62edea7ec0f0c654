#include "quell/shaping/impulse_sequence.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "quell/core/validate.hpp"

namespace quell::shaping {

namespace {
constexpr const char* kWhere = "shaping::ImpulseSequence";
}

ImpulseSequence::ImpulseSequence() : impulses_{{0.0, 1.0}} {}

ImpulseSequence::ImpulseSequence(std::vector<Impulse> impulses) {
  if (impulses.empty()) fail_input(kWhere, "impulses is empty; a shaper needs at least 1 impulse");
  for (std::size_t i = 0; i < impulses.size(); ++i) {
    const std::string n = "impulses[" + std::to_string(i) + "]";
    require_non_negative(kWhere, n + ".time_s", impulses[i].time_s, "s");
    require_finite(kWhere, n + ".amplitude", impulses[i].amplitude);
  }
  std::stable_sort(impulses.begin(), impulses.end(),
                   [](const Impulse& a, const Impulse& b) { return a.time_s < b.time_s; });
  impulses_.reserve(impulses.size());
  for (const Impulse& imp : impulses) {
    if (!impulses_.empty() && imp.time_s - impulses_.back().time_s <= kMergeTolerance_s) {
      impulses_.back().amplitude += imp.amplitude;
    } else {
      impulses_.push_back(imp);
    }
  }
  std::erase_if(impulses_, [](const Impulse& imp) { return imp.amplitude == 0.0; });
  double sum = 0.0;
  for (const Impulse& imp : impulses_) sum += imp.amplitude;
  if (impulses_.empty() || !(std::abs(sum) > 0.0))
    fail_input(kWhere,
               "total gain (sum of amplitudes) = " + format_number(sum) + " must be non-zero");
}

double ImpulseSequence::duration_s() const {
  return impulses_.back().time_s - impulses_.front().time_s;
}

double ImpulseSequence::gain() const {
  double sum = 0.0;
  for (const Impulse& imp : impulses_) sum += imp.amplitude;
  return sum;
}

double ImpulseSequence::centroid_s() const {
  double sum_at = 0.0;
  for (const Impulse& imp : impulses_) sum_at += imp.amplitude * imp.time_s;
  return sum_at / gain();
}

ImpulseSequence ImpulseSequence::shifted(double delay_s) const {
  require_finite("shaping::ImpulseSequence::shifted", "delay_s", delay_s, "s");
  std::vector<Impulse> out = impulses_;
  for (Impulse& imp : out) imp.time_s += delay_s;
  return ImpulseSequence(std::move(out));
}

ImpulseSequence ImpulseSequence::normalized() const {
  const double g = gain();
  std::vector<Impulse> out = impulses_;
  for (Impulse& imp : out) imp.amplitude /= g;
  return ImpulseSequence(std::move(out));
}

ImpulseSequence convolve(const ImpulseSequence& a, const ImpulseSequence& b) {
  std::vector<Impulse> out;
  out.reserve(a.size() * b.size());
  for (const Impulse& x : a.impulses())
    for (const Impulse& y : b.impulses())
      out.push_back({x.time_s + y.time_s, x.amplitude * y.amplitude});
  return ImpulseSequence(std::move(out));
}

}  // namespace quell::shaping
