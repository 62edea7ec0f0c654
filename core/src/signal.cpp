#include "quell/core/signal.hpp"

#include <cmath>
#include <string>

#include "quell/core/validate.hpp"

namespace quell {

double Signal::end_s() const {
  return values.empty() ? t0_s : time_s(values.size() - 1);
}

double Signal::at(double t_s) const {
  if (values.empty()) return 0.0;
  const double u = (t_s - t0_s) / dt_s;
  if (!(u > 0.0)) return values.front();
  const double last = static_cast<double>(values.size() - 1);
  if (u >= last) return values.back();
  const auto k = static_cast<std::size_t>(u);
  const double frac = u - static_cast<double>(k);
  return values[k] + frac * (values[k + 1] - values[k]);
}

void Signal::validate(std::string_view where, std::string_view name) const {
  const std::string n(name);
  require_finite(where, n + ".t0_s", t0_s, "s");
  require_positive(where, n + ".dt_s", dt_s, "s");
  if (values.empty()) fail_input(where, n + " has no samples; it needs at least 1");
  for (std::size_t k = 0; k < values.size(); ++k)
    if (!std::isfinite(values[k]))
      fail_input(where, n + "[" + std::to_string(k) + "] = " + format_number(values[k]) +
                            " must be finite");
}

Signal Trajectory::axis(std::size_t a) const {
  return Signal{t0_s, dt_s, axes.at(a)};
}

void Trajectory::validate(std::string_view where, std::string_view name) const {
  const std::string n(name);
  require_finite(where, n + ".t0_s", t0_s, "s");
  require_positive(where, n + ".dt_s", dt_s, "s");
  if (axes.empty()) fail_input(where, n + " has no axes; it needs at least 1");
  for (std::size_t a = 0; a < axes.size(); ++a) {
    if (axes[a].size() != axes[0].size())
      fail_input(where, n + ".axes[" + std::to_string(a) + "] has " +
                            std::to_string(axes[a].size()) + " samples; every axis must have " +
                            std::to_string(axes[0].size()));
    for (std::size_t k = 0; k < axes[a].size(); ++k)
      if (!std::isfinite(axes[a][k]))
        fail_input(where, n + ".axes[" + std::to_string(a) + "][" + std::to_string(k) +
                              "] = " + format_number(axes[a][k]) + " must be finite");
  }
  if (axes[0].empty()) fail_input(where, n + " has no samples; it needs at least 1");
}

}  // namespace quell
