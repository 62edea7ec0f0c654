#include "quell/dynamics/vibration.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <string>

#include "quell/core/validate.hpp"

namespace quell::dynamics {

double fft_mode_amplitude(const Signal& response, double t_start_s, std::size_t samples,
                          double frequency_hz, double settle) {
  constexpr const char* kWhere = "dynamics::fft_mode_amplitude";
  response.validate(kWhere, "response");
  require_positive(kWhere, "frequency_hz", frequency_hz, "Hz");
  require_finite(kWhere, "t_start_s", t_start_s, "s");
  require_finite(kWhere, "settle", settle);
  require_count_at_least(kWhere, "samples", samples, 2);
  const double k0 = std::ceil((t_start_s - response.t0_s) / response.dt_s - 1e-9);
  if (k0 < 0.0 || k0 + static_cast<double>(samples) > static_cast<double>(response.size()))
    fail_input(kWhere, "the window of " + std::to_string(samples) +
                           " samples from t_start_s = " + format_number(t_start_s) +
                           " s does not fit in the record (" + std::to_string(response.size()) +
                           " samples from " + format_number(response.t0_s) + " s)");
  const auto start = static_cast<std::size_t>(k0);
  const double dphi = -2.0 * std::numbers::pi * frequency_hz * response.dt_s;
  std::complex<double> acc = 0.0;
  for (std::size_t k = 0; k < samples; ++k)
    acc += (response.values[start + k] - settle) * std::polar(1.0, dphi * static_cast<double>(k));
  return 2.0 * std::abs(acc) / static_cast<double>(samples);
}

std::optional<double> settling_time_s(const Signal& response, double target, double move,
                                      double band) {
  constexpr const char* kWhere = "dynamics::settling_time_s";
  response.validate(kWhere, "response");
  require_finite(kWhere, "target", target);
  require_finite(kWhere, "move", move);
  if (move == 0.0) fail_input(kWhere, "move = 0 has no settling band; give the moved distance");
  require_in_range(kWhere, "band", band, 0.0, false, 1.0, false);
  const double tol = band * std::abs(move);
  std::size_t k = response.size();
  while (k > 0 && std::abs(response.values[k - 1] - target) <= tol) --k;
  if (k == response.size()) return std::nullopt;
  return response.time_s(k);
}

}  // namespace quell::dynamics
