#include "quell/shaping/lowpass.hpp"

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"

namespace quell::shaping {

LowPass design_lowpass(double pass_hz, double stop_hz, int taps, double sample_rate_hz) {
  constexpr const char* kWhere = "shaping::design_lowpass";
  require_positive(kWhere, "pass_hz", pass_hz, "Hz");
  require_positive(kWhere, "sample_rate_hz", sample_rate_hz, "Hz");
  require_in_range(kWhere, "stop_hz", stop_hz, pass_hz, false, 0.5 * sample_rate_hz, false, "Hz");
  if (taps < 3 || taps > 4097)
    fail_input(kWhere, "taps = " + std::to_string(taps) + " must be in [3, 4097]");
  // Linear-phase least-squares FIR (the standard "firls" method): symmetric taps chosen to
  // minimise the squared error to 1 over the pass band plus 10 x the squared gain over the
  // stop band, on a dense grid; then scaled to unity gain at 0 Hz.
  const int m = (taps - 1) / 2;  // for even taps the half-sample symmetric form is used
  const bool even = taps % 2 == 0;
  const int unknowns = even ? taps / 2 : m + 1;
  auto basis = [&](int j, double w) {  // w in rad/sample
    return even ? 2.0 * std::cos(w * (j + 0.5)) : (j == 0 ? 1.0 : 2.0 * std::cos(w * j));
  };
  const int grid = 40 * taps;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(unknowns, unknowns);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(unknowns);
  for (int g = 0; g <= grid; ++g) {
    const double f = 0.5 * sample_rate_hz * g / grid;
    double weight = 0.0, target = 0.0;
    if (f <= pass_hz) {
      weight = 1.0;
      target = 1.0;
    } else if (f >= stop_hz) {
      weight = 10.0;
    } else {
      continue;  // transition band: free
    }
    const double w = kTwoPi * f / sample_rate_hz;
    Eigen::VectorXd phi(unknowns);
    for (int j = 0; j < unknowns; ++j) phi(j) = basis(j, w);
    a += weight * phi * phi.transpose();
    b += weight * target * phi;
  }
  const Eigen::VectorXd c = a.ldlt().solve(b);
  std::vector<double> h(static_cast<std::size_t>(taps));
  const double mid = 0.5 * (taps - 1);
  for (int k = 0; k < taps; ++k) {
    const int j = even ? static_cast<int>(std::abs(k - mid) - 0.5 + 1e-9) : std::abs(k - m);
    h[static_cast<std::size_t>(k)] = c(j);
  }
  double sum = 0.0;
  for (double v : h) sum += v;
  std::vector<Impulse> imps;
  for (int k = 0; k < taps; ++k)
    imps.push_back({k / sample_rate_hz, h[static_cast<std::size_t>(k)] / sum});
  LowPass lp;
  lp.pass_hz = pass_hz;
  lp.stop_hz = stop_hz;
  lp.taps = taps;
  lp.sample_rate_hz = sample_rate_hz;
  lp.filter = ImpulseSequence(std::move(imps));
  lp.delay_s = mid / sample_rate_hz;
  return lp;
}

}  // namespace quell::shaping
