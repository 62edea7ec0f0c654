#include "quell/shaping/closed_form.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"

namespace quell::shaping {

namespace {

void validate(const char* where, double frequency_hz, double zeta) {
  require_positive(where, "frequency_hz", frequency_hz, "Hz");
  require_damping(where, "zeta", zeta);
}

void validate_vtol(const char* where, double vtol) {
  require_in_range(where, "vtol", vtol, 0.0, false, 1.0, false);
}

ImpulseSequence make(const std::vector<double>& amplitudes, const std::vector<double>& times) {
  std::vector<Impulse> imps;
  double sum = 0.0;
  for (double a : amplitudes) sum += a;
  for (std::size_t i = 0; i < amplitudes.size(); ++i)
    imps.push_back({times[i], amplitudes[i] / sum});
  return ImpulseSequence(std::move(imps));
}

}  // namespace

ImpulseSequence zv_derivative(double frequency_hz, double zeta, int derivatives) {
  constexpr const char* kWhere = "shaping::zv_derivative";
  validate(kWhere, frequency_hz, zeta);
  if (derivatives < 0 || derivatives > 16)
    fail_input(kWhere, "derivatives = " + std::to_string(derivatives) + " must be in [0, 16]");
  const double k = std::exp(-zeta * kPi / std::sqrt(1.0 - zeta * zeta));
  const double half_td = 0.5 * damped_period_s(frequency_hz, zeta);
  const int n = derivatives + 1;
  std::vector<double> amps;
  std::vector<double> times;
  double binom = 1.0;
  for (int i = 0; i <= n; ++i) {
    amps.push_back(binom * std::pow(k, i));
    times.push_back(i * half_td);
    binom = binom * (n - i) / (i + 1);
  }
  return make(amps, times);
}

ImpulseSequence mzv(double frequency_hz, double zeta) {
  validate("shaping::mzv", frequency_hz, zeta);
  const double k = std::exp(-0.75 * zeta * kPi / std::sqrt(1.0 - zeta * zeta));
  const double td = damped_period_s(frequency_hz, zeta);
  const double a1 = 1.0 - 1.0 / std::sqrt(2.0);
  const double a2 = std::sqrt(2.0) - 1.0;
  return make({a1, a2 * k, a1 * k * k}, {0.0, 0.375 * td, 0.75 * td});
}

ImpulseSequence ei_undamped(double frequency_hz, double vtol) {
  validate("shaping::ei_undamped", frequency_hz, 0.0);
  validate_vtol("shaping::ei_undamped", vtol);
  const double t = 1.0 / frequency_hz;
  return make({(1 + vtol) / 4, (1 - vtol) / 2, (1 + vtol) / 4}, {0.0, 0.5 * t, t});
}

ImpulseSequence ei_fit(double frequency_hz, double zeta, double vtol) {
  validate("shaping::ei_fit", frequency_hz, zeta);
  validate_vtol("shaping::ei_fit", vtol);
  const double v = vtol;
  const double z = zeta;
  const double td = damped_period_s(frequency_hz, zeta);
  const double a1 =
      0.2497 + 0.2496 * v + 0.8001 * z + 1.233 * v * z + 0.4960 * z * z + 3.173 * v * z * z;
  const double a3 =
      0.2515 + 0.2147 * v - 0.8325 * z + 1.415 * v * z + 0.8518 * z * z - 4.901 * v * z * z;
  const double a2 = 1.0 - (a1 + a3);
  const double t2 = (0.5000 + 0.4616 * v * z + 4.262 * v * z * z + 1.756 * v * z * z * z +
                     8.578 * v * v * z - 108.6 * v * v * z * z + 337.0 * v * v * z * z * z) *
                    td;
  return make({a1, a2, a3}, {0.0, t2, td});
}

ImpulseSequence ei2_undamped(double frequency_hz, double vtol) {
  validate("shaping::ei2_undamped", frequency_hz, 0.0);
  validate_vtol("shaping::ei2_undamped", vtol);
  const double v2 = vtol * vtol;
  const double x = std::cbrt(v2 * (std::sqrt(1.0 - v2) + 1.0));
  const double a1 = (3 * x * x + 2 * x + 3 * v2) / (16 * x);
  const double t = 1.0 / frequency_hz;
  return make({a1, 0.5 - a1, 0.5 - a1, a1}, {0.0, 0.5 * t, t, 1.5 * t});
}

ImpulseSequence ei2_fit_v5(double frequency_hz, double zeta) {
  validate("shaping::ei2_fit_v5", frequency_hz, zeta);
  const double z = zeta;
  const double td = damped_period_s(frequency_hz, zeta);
  const double a1 = 0.1608 + 0.7475 * z + 1.948 * z * z - 0.4882 * z * z * z;
  const double a3 = 0.3394 - 0.5466 * z - 1.1354 * z * z + 2.6167 * z * z * z;
  const double a4 = 0.1589 - 0.5255 * z + 0.4152 * z * z + 1.0164 * z * z * z;
  const double a2 = 1.0 - (a1 + a3 + a4);
  const double t2 = (0.5000 + 0.1426 * z - 0.6243 * z * z + 6.590 * z * z * z) * td;
  const double t3 = (1.0 + 0.17226 * z - 1.725 * z * z + 10.058 * z * z * z) * td;
  return make({a1, a2, a3, a4}, {0.0, t2, t3, 1.5 * td});
}

ImpulseSequence ei3_undamped(double frequency_hz, double vtol) {
  validate("shaping::ei3_undamped", frequency_hz, 0.0);
  validate_vtol("shaping::ei3_undamped", vtol);
  const double v = vtol;
  const double a1 = (1 + 3 * v + 2 * std::sqrt(2 * v * (v + 1))) / 16;
  const double a2 = (1 - v) / 4;
  const double a3 = 1 - 2 * (a1 + a2);
  const double t = 1.0 / frequency_hz;
  return make({a1, a2, a3, a2, a1}, {0.0, 0.5 * t, t, 1.5 * t, 2 * t});
}

ImpulseSequence ei_multi_hump_undamped(double frequency_hz, double vtol, int humps) {
  constexpr const char* kWhere = "shaping::ei_multi_hump_undamped";
  validate(kWhere, frequency_hz, 0.0);
  validate_vtol(kWhere, vtol);
  if (humps < 1 || humps > 40)
    fail_input(kWhere, "humps = " + std::to_string(humps) + " must be in [1, 40]");
  const auto n = static_cast<std::size_t>(humps + 2);
  const bool odd = humps % 2 == 1;
  const int degree = odd ? (humps + 1) / 2 : humps + 1;
  const double x1 = std::cosh(std::acosh(1.0 / vtol) / degree);
  auto cheb = [degree](double x) {
    if (std::abs(x) <= 1.0) return std::cos(degree * std::acos(x));
    const double c = std::cosh(degree * std::acosh(std::abs(x)));
    return (x < 0 && degree % 2 == 1) ? -c : c;
  };
  // R(theta): the real vibration vector about the middle of the sequence, theta = phi / 2.
  auto vib = [&](double theta) {
    const double x =
        odd ? 0.5 * (x1 + 1.0) * std::cos(2 * theta) + 0.5 * (x1 - 1.0) : x1 * std::cos(theta);
    return vtol * cheb(x);
  };
  // Cosine coefficients in theta by a DFT on a grid fine enough to be exact; impulse k
  // (time k T/2) carries harmonic |2k - (n - 1)|.
  const std::size_t grid = 8 * n;
  std::vector<double> amps(n), times(n), at(grid);  // at: R on the grid, once for every k
  for (std::size_t j = 0; j < grid; ++j)
    at[j] = vib(kTwoPi * static_cast<double>(j) / static_cast<double>(grid));
  const double t = 1.0 / frequency_hz;
  for (std::size_t k = 0; k < n; ++k) {
    const auto h =
        static_cast<std::size_t>(std::abs(2 * static_cast<long>(k) - static_cast<long>(n - 1)));
    double c = 0.0;
    for (std::size_t j = 0; j < grid; ++j) {
      const double th = kTwoPi * static_cast<double>(j) / static_cast<double>(grid);
      c += at[j] * std::cos(static_cast<double>(h) * th);
    }
    c /= static_cast<double>(grid);
    amps[k] = c;  // R = sum A_k exp(i h_k theta): pairs +-h give 2 A cos(h theta), and c_h = A
    times[k] = 0.5 * t * static_cast<double>(k);
  }
  return make(amps, times);
}

HumpFeatures ei_multi_hump_features(double vtol, int humps) {
  validate_vtol("shaping::ei_multi_hump_features", vtol);
  if (humps < 1 || humps > 40)
    fail_input("shaping::ei_multi_hump_features",
               "humps = " + std::to_string(humps) + " must be in [1, 40]");
  const bool odd = humps % 2 == 1;
  const int d = odd ? (humps + 1) / 2 : humps + 1;
  const double x1 = std::cosh(std::acosh(1.0 / vtol) / d);
  // theta = pi r / 2; Q odd: x = ((x1 + 1) cos 2 theta + (x1 - 1)) / 2, Q even: x = x1 cos theta.
  auto ratio_of = [&](double x) {
    const double theta = odd ? 0.5 * std::acos((2 * x - (x1 - 1)) / (x1 + 1)) : std::acos(x / x1);
    return 2 * theta / kPi;
  };
  // Chebyshev T_d on [-1, 1]: extrema at cos(k pi / d), roots at cos((k - 1/2) pi / d). Going
  // down in ratio from 1 (x = -1 for Q odd, x = 0 for Q even) towards r = 0 (x = x1 > 1).
  std::vector<std::pair<double, bool>> feats;  // (x, is zero)
  for (int k = 1; k <= d; ++k) feats.push_back({std::cos((k - 0.5) * kPi / d), true});
  for (int k = 1; k < d; ++k) feats.push_back({std::cos(k * kPi / d), false});
  HumpFeatures out;
  std::vector<std::pair<double, bool>> below;
  for (const auto& [x, zero] : feats) {
    if (!odd && x <= 1e-15)
      continue;  // Q even: only x in (0, 1] lies below the modelling frequency
    below.push_back({ratio_of(x), zero});
  }
  std::sort(below.begin(), below.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& [r, zero] : below) {
    out.lower.push_back(r);
    out.lower_is_zero.push_back(zero);
  }
  return out;
}

}  // namespace quell::shaping
