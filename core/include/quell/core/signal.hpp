#pragma once
/// Uniformly sampled signals and multi-axis trajectories (SI units).

#include <cstddef>
#include <string_view>
#include <vector>

namespace quell {

/// A scalar signal sampled at t0_s + k * dt_s, k = 0 .. values.size()-1.
struct Signal {
  double t0_s = 0.0;
  double dt_s = 1e-3;
  std::vector<double> values;

  [[nodiscard]] std::size_t size() const { return values.size(); }
  [[nodiscard]] double time_s(std::size_t k) const { return t0_s + static_cast<double>(k) * dt_s; }
  /// Time of the last sample (t0_s for an empty signal).
  [[nodiscard]] double end_s() const;
  /// Linear interpolation at time t; before the first sample it holds the first
  /// value, after the last it holds the last (a command at rest outside its record).
  [[nodiscard]] double at(double t_s) const;
  /// Throws std::invalid_argument (naming `where`) unless dt > 0, t0 finite, values finite,
  /// non-empty.
  void validate(std::string_view where, std::string_view name) const;
};

/// Several axes sampled on one time grid: axes[a][k] is axis a at t0_s + k * dt_s (m).
struct Trajectory {
  double t0_s = 0.0;
  double dt_s = 1e-3;
  std::vector<std::vector<double>> axes;

  [[nodiscard]] std::size_t axis_count() const { return axes.size(); }
  [[nodiscard]] std::size_t size() const { return axes.empty() ? 0 : axes.front().size(); }
  [[nodiscard]] double time_s(std::size_t k) const { return t0_s + static_cast<double>(k) * dt_s; }
  /// One axis as a Signal (copies).
  [[nodiscard]] Signal axis(std::size_t a) const;
  /// Throws unless dt > 0, at least one axis, all axes equally long and finite.
  void validate(std::string_view where, std::string_view name) const;
};

}  // namespace quell
