#include "quell/dynamics/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Eigenvalues>

#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"

namespace quell::dynamics {

namespace {

constexpr std::int64_t kMaxShaperSteps = 100000;

std::complex<double> unit_phasor(double frequency_hz, double dt_s) {
  return std::polar(1.0, -rad_per_s(frequency_hz) * dt_s);  // z^-1 on the unit circle
}

/// sum_i taps[i] z^-i on the unit circle (zero taps skipped: shapers are sparse).
std::complex<double> taps_response(const std::vector<double>& taps, double frequency_hz,
                                   double dt_s) {
  const double theta = -rad_per_s(frequency_hz) * dt_s;
  std::complex<double> s = 0.0;
  for (std::size_t i = 0; i < taps.size(); ++i)
    if (taps[i] != 0.0) s += std::polar(taps[i], theta * static_cast<double>(i));
  return s;
}

}  // namespace

GridShaper::GridShaper(const shaping::ImpulseSequence& sequence, double dt_s) : dt_s_(dt_s) {
  constexpr const char* kWhere = "dynamics::GridShaper";
  require_positive(kWhere, "dt_s", dt_s, "s");
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    const double steps = sequence[i].time_s / dt_s;
    const double k = std::round(steps);
    if (std::abs(steps - k) > 1e-9 * std::max(1.0, k))
      fail_input(kWhere, "impulse " + std::to_string(i) + " at time_s = " +
                             format_number(sequence[i].time_s) + " s is " + format_number(steps) +
                             " servo steps of dt_s = " + format_number(dt_s) +
                             " s; an in-loop shaper needs impulses at integer steps (put it on "
                             "the grid first: shaping::to_grid / design_digital)");
    if (k > static_cast<double>(kMaxShaperSteps))
      fail_input(kWhere, "the shaper spans " + format_number(k) + " steps; at most " +
                             std::to_string(kMaxShaperSteps) + " are allowed");
    const auto ki = static_cast<std::size_t>(k);
    if (taps_.size() <= ki) taps_.resize(ki + 1, 0.0);
    taps_[ki] += sequence[i].amplitude;
  }
}

std::complex<double> GridShaper::response(double frequency_hz) const {
  return taps_response(taps_, frequency_hz, dt_s_);
}

std::vector<std::complex<double>> GridShaper::zeros() const {
  std::size_t first = 0;
  while (first < taps_.size() && taps_[first] == 0.0) ++first;
  const std::size_t deg = taps_.size() - 1 - first;
  if (deg == 0) return {};
  // Companion matrix of z^deg + (a_{first+1}/a_first) z^(deg-1) + ... .
  Eigen::MatrixXd comp = Eigen::MatrixXd::Zero(deg, deg);
  for (std::size_t j = 0; j < deg; ++j) comp(0, j) = -taps_[first + 1 + j] / taps_[first];
  for (std::size_t i = 1; i < deg; ++i) comp(i, i - 1) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(comp, false);
  const Eigen::VectorXcd ev = es.eigenvalues();
  return {ev.data(), ev.data() + ev.size()};
}

std::optional<std::string> GridShaper::inverse_obstacle() const {
  if (taps_.front() == 0.0)
    return std::string(
        "the shaper's first impulse is not at step 0, so S^-1 would have to "
        "predict the measurement (not causal)");
  double worst = 0.0;
  for (const auto& z : zeros()) worst = std::max(worst, std::abs(z));
  if (worst >= 1.0 - 1e-9)
    return "S has a zero at |z| = " + format_number(worst) +
           (worst > 1.0 + 1e-9 ? " outside" : " on") +
           " the unit circle, so S^-1 (whose poles are the zeros of S) is not a stable filter; "
           "undamped and negative shapers have such zeros, a shaper designed for a damped mode "
           "(zeta > 0) with positive amplitudes usually has not";
  return std::nullopt;
}

Expected<ClosedLoop> ClosedLoop::create(const StateSpace& plant, const LoopSettings& settings) {
  constexpr const char* kWhere = "dynamics::ClosedLoop";
  plant.validate(kWhere);
  if (plant.inputs() != 1)
    fail_input(kWhere, "the plant has " + std::to_string(plant.inputs()) +
                           " inputs; the loop drives exactly one");
  require_positive(kWhere, "servo_rate_hz", settings.servo_rate_hz, "Hz");
  require_positive(kWhere, "gains.kp", settings.gains.kp);
  require_non_negative(kWhere, "gains.ki", settings.gains.ki);
  require_non_negative(kWhere, "gains.kd", settings.gains.kd);
  if (settings.effort_limit) require_positive(kWhere, "effort_limit", *settings.effort_limit);
  require_in_range(kWhere, "alpha", settings.alpha, 0.0, true, 1.0, true);
  ClosedLoop loop;
  loop.plant_ = plant;
  loop.settings_ = settings;
  loop.feedback_ = plant.output_index(settings.feedback_output);
  if (plant.d(loop.feedback_, 0) != 0.0)
    fail_input(kWhere, "feedback_output '" + settings.feedback_output +
                           "' depends directly on the effort (D != 0): an algebraic loop");
  loop.plant_d_ = discretize(plant, 1.0 / settings.servo_rate_hz);
  loop.n_ = plant.states();
  if (settings.shaper) {
    GridShaper g(*settings.shaper, loop.plant_d_.dt_s);
    if (settings.alpha > 0.0)
      if (auto why = g.inverse_obstacle())
        return no_solution("alpha = " + format_number(settings.alpha) +
                           " needs the inverse shaper S^-1 in the feedback path, but " + *why);
    loop.taps_ = g.taps();
  }
  loop.taps_n_ = static_cast<Eigen::Index>(loop.taps_.size()) - 1;
  return loop;
}

// State layout: x (n) | e[k-1] | integral | v[k-1..k-N] | w[k-1..k-N].
ClosedLoop::StepOut ClosedLoop::step(Eigen::VectorXd& z, double r, bool saturate) const {
  const Eigen::Index n = n_, nt = taps_n_;
  const double dt = plant_d_.dt_s, alpha = settings_.shaper ? settings_.alpha : 0.0;
  const PidGains& g = settings_.gains;
  const double y = plant_d_.c.row(feedback_).dot(z.head(n));
  double w = 0.0;
  if (alpha > 0.0) {
    double acc = y;
    for (Eigen::Index i = 1; i <= nt; ++i) acc -= taps_[i] * z(n + 2 + nt + i - 1);
    w = acc / taps_[0];
  }
  const double f = (1.0 - alpha) * y + alpha * w;
  StepOut out;
  out.e = r - f;
  // Without integral action the integrator state is kept at 0 (else a spurious pole at z = 1).
  const double integral = g.ki > 0.0 ? z(n + 1) + out.e * dt : 0.0;
  const double v = g.kp * out.e + g.kd * (out.e - z(n)) / dt + g.ki * integral;
  double u = taps_[0] * v;
  for (Eigen::Index i = 1; i <= nt; ++i) u += taps_[i] * z(n + 2 + i - 1);
  if (saturate && settings_.effort_limit && std::abs(u) > *settings_.effort_limit) {
    u = std::copysign(*settings_.effort_limit, u);
    out.saturated = true;
  }
  out.u = u;
  z.head(n) = plant_d_.phi * z.head(n) + plant_d_.gamma0.col(0) * u;
  z(n) = out.e;
  z(n + 1) = integral;
  for (Eigen::Index i = nt; i >= 2; --i) {
    z(n + 2 + i - 1) = z(n + 2 + i - 2);
    z(n + 2 + nt + i - 1) = z(n + 2 + nt + i - 2);
  }
  if (nt >= 1) {
    z(n + 2) = v;
    z(n + 2 + nt) = w;
  }
  return out;
}

LoopResponse ClosedLoop::simulate(const std::vector<double>& reference) const {
  constexpr const char* kWhere = "dynamics::ClosedLoop::simulate";
  if (reference.empty()) fail_input(kWhere, "the reference is empty");
  for (std::size_t k = 0; k < reference.size(); ++k)
    require_finite(kWhere, "reference[" + std::to_string(k) + "]", reference[k], "m");
  LoopResponse out;
  out.dt_s = plant_d_.dt_s;
  out.reference = reference;
  const std::size_t len = reference.size();
  out.outputs.assign(plant_.outputs(), std::vector<double>(len));
  out.effort.resize(len);
  out.error.resize(len);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(n_ + 2 + 2 * taps_n_);
  Eigen::VectorXd x(n_);
  for (std::size_t k = 0; k < len; ++k) {
    x = z.head(n_);
    const StepOut s = step(z, reference[k], true);
    for (Eigen::Index o = 0; o < plant_.outputs(); ++o)
      out.outputs[o][k] = plant_d_.c.row(o).dot(x) + plant_d_.d(o, 0) * s.u;
    out.effort[k] = s.u;
    out.error[k] = s.e;
    if (s.saturated) ++out.saturated_samples;
  }
  return out;
}

std::complex<double> ClosedLoop::plant_response(double frequency_hz) const {
  require_non_negative("dynamics::ClosedLoop::plant_response", "frequency_hz", frequency_hz, "Hz");
  const std::complex<double> zz = std::conj(unit_phasor(frequency_hz, dt_s()));  // e^{jwT}
  const Eigen::MatrixXcd m =
      zz * Eigen::MatrixXcd::Identity(n_, n_) - plant_d_.phi.cast<std::complex<double>>();
  const Eigen::VectorXcd x =
      m.partialPivLu().solve(plant_d_.gamma0.col(0).cast<std::complex<double>>());
  return (plant_d_.c.row(feedback_).cast<std::complex<double>>() * x)(0);
}

std::complex<double> ClosedLoop::controller_response(double frequency_hz) const {
  const std::complex<double> zi = unit_phasor(frequency_hz, dt_s());
  const PidGains& g = settings_.gains;
  std::complex<double> c = g.kp + g.kd * (1.0 - zi) / dt_s();
  if (g.ki > 0.0) c += g.ki * dt_s() / (1.0 - zi);
  return c;
}

std::complex<double> ClosedLoop::loop_gain(double frequency_hz) const {
  const double alpha = settings_.shaper ? settings_.alpha : 0.0;
  const std::complex<double> s = taps_response(taps_, frequency_hz, dt_s());
  return controller_response(frequency_hz) * plant_response(frequency_hz) *
         ((1.0 - alpha) * s + alpha);
}

std::complex<double> ClosedLoop::closed_loop_response(double frequency_hz) const {
  const std::complex<double> s = taps_response(taps_, frequency_hz, dt_s());
  return controller_response(frequency_hz) * s * plant_response(frequency_hz) /
         (1.0 + loop_gain(frequency_hz));
}

LoopMargins ClosedLoop::margins() const {
  LoopMargins m;
  const double f_lo = 1e-3, f_hi = 0.5 / dt_s() * (1.0 - 1e-6);
  constexpr int kPoints = 20000;
  auto freq = [&](int i) { return f_lo * std::pow(f_hi / f_lo, double(i) / (kPoints - 1)); };
  auto refine = [](auto&& g, double a, double b) {
    double ga = g(a);
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (a + b), gm = g(mid);
      if ((gm > 0) == (ga > 0)) {
        a = mid;
        ga = gm;
      } else {
        b = mid;
      }
    }
    return 0.5 * (a + b);
  };
  auto mag_minus_one = [&](double f) { return std::abs(loop_gain(f)) - 1.0; };
  auto imag_part = [&](double f) { return loop_gain(f).imag(); };
  const double t0 = std::abs(closed_loop_response(f_lo));
  auto below_bw = [&](double f) { return std::abs(closed_loop_response(f)) - t0 / std::sqrt(2.0); };
  double prev_f = freq(0);
  std::complex<double> prev_l = loop_gain(prev_f);
  double prev_bw = below_bw(prev_f);
  for (int i = 1; i < kPoints; ++i) {
    const double f = freq(i);
    const std::complex<double> l = loop_gain(f);
    if ((std::abs(l) > 1.0) != (std::abs(prev_l) > 1.0)) {
      const double fc = refine(mag_minus_one, prev_f, f);
      const std::complex<double> lc = loop_gain(fc);
      double pm = std::arg(lc) + std::numbers::pi;  // angle from -1
      if (pm > std::numbers::pi) pm -= 2 * std::numbers::pi;
      const double pm_deg = pm * 180.0 / std::numbers::pi;
      if (!m.phase_margin_deg || std::abs(pm_deg) < std::abs(*m.phase_margin_deg)) {
        m.phase_margin_deg = pm_deg;
        m.gain_crossover_hz = fc;
      }
    }
    if ((l.imag() > 0.0) != (prev_l.imag() > 0.0)) {
      const double fp = refine(imag_part, prev_f, f);
      const std::complex<double> lp = loop_gain(fp);
      if (lp.real() < 0.0) {
        const double gm = 1.0 / std::abs(lp);
        if (!m.gain_margin || gm < *m.gain_margin) {
          m.gain_margin = gm;
          m.phase_crossover_hz = fp;
        }
      }
    }
    const double bw = below_bw(f);
    if (!m.bandwidth_hz && prev_bw >= 0.0 && bw < 0.0) m.bandwidth_hz = refine(below_bw, prev_f, f);
    prev_f = f;
    prev_l = l;
    prev_bw = bw;
  }
  for (const auto& p : closed_loop_poles())
    m.max_pole_magnitude = std::max(m.max_pole_magnitude, std::abs(p));
  m.stable = m.max_pole_magnitude < 1.0;
  return m;
}

Eigen::MatrixXd ClosedLoop::closed_loop_matrix() const {
  const Eigen::Index dim = n_ + 2 + 2 * taps_n_;
  Eigen::MatrixXd a(dim, dim);
  for (Eigen::Index j = 0; j < dim; ++j) {
    Eigen::VectorXd z = Eigen::VectorXd::Unit(dim, j);
    step(z, 0.0, false);  // linear: the image of a unit state is one column
    a.col(j) = z;
  }
  return a;
}

std::vector<std::complex<double>> ClosedLoop::closed_loop_poles() const {
  Eigen::EigenSolver<Eigen::MatrixXd> es(closed_loop_matrix(), false);
  const Eigen::VectorXcd ev = es.eigenvalues();
  return {ev.data(), ev.data() + ev.size()};
}

}  // namespace quell::dynamics
