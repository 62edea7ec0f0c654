#include "quell/shaping/apply.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "quell/core/validate.hpp"

namespace quell::shaping {

Signal apply(const ImpulseSequence& shaper, const Signal& command) {
  command.validate("shaping::apply", "command");
  const std::size_t n_in = command.values.size();
  const double dt = command.dt_s;
  const auto extra = static_cast<std::size_t>(std::ceil(shaper.last_time_s() / dt - 1e-9));
  const std::size_t n_out = n_in + extra;
  Signal out{command.t0_s, dt, std::vector<double>(n_out, 0.0)};
  const double* u = command.values.data();
  const auto last = static_cast<std::int64_t>(n_in) - 1;
  auto sample = [&](std::int64_t k) { return u[k < 0 ? 0 : (k > last ? last : k)]; };
  for (const Impulse& imp : shaper.impulses()) {
    // t_k - t_i falls between samples k - m - 1 and k - m: weight (1 - frac) on k - m.
    const double shift = imp.time_s / dt;
    const auto m = static_cast<std::int64_t>(std::floor(shift));
    const double frac = shift - static_cast<double>(m);
    const double a0 = imp.amplitude * (1.0 - frac);
    const double a1 = imp.amplitude * frac;
    double* y = out.values.data();
    for (std::int64_t k = 0; k < static_cast<std::int64_t>(n_out); ++k)
      y[k] += a0 * sample(k - m) + a1 * sample(k - m - 1);
  }
  return out;
}

std::vector<ImpulseSequence> align(const std::vector<ImpulseSequence>& shapers,
                                   DelayAlignment alignment) {
  if (alignment == DelayAlignment::kNone || shapers.empty()) return shapers;
  double target = shapers.front().centroid_s();
  for (const ImpulseSequence& s : shapers) target = std::max(target, s.centroid_s());
  std::vector<ImpulseSequence> out;
  for (const ImpulseSequence& s : shapers) out.push_back(s.shifted(target - s.centroid_s()));
  return out;
}

Trajectory apply(const std::vector<ImpulseSequence>& shapers, const Trajectory& command,
                 DelayAlignment alignment) {
  command.validate("shaping::apply", "command");
  if (shapers.size() != command.axis_count())
    fail_input("shaping::apply", "shapers has " + std::to_string(shapers.size()) +
                                     " sequences but the command has " +
                                     std::to_string(command.axis_count()) + " axes");
  const std::vector<ImpulseSequence> aligned = align(shapers, alignment);
  Trajectory out{command.t0_s, command.dt_s, {}};
  std::size_t n = 0;
  for (std::size_t a = 0; a < command.axis_count(); ++a) {
    out.axes.push_back(apply(aligned[a], command.axis(a)).values);
    n = std::max(n, out.axes.back().size());
  }
  for (auto& axis : out.axes) axis.resize(n, axis.back());
  return out;
}

}  // namespace quell::shaping
