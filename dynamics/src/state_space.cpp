#include "quell/dynamics/state_space.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>

#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"

namespace quell::dynamics {

namespace {

bool all_finite(const Eigen::MatrixXd& m) {
  return m.size() == 0 || m.allFinite();
}

std::string idx(const char* name, std::size_t i) {
  return std::string(name) + "[" + std::to_string(i) + "]";
}

}  // namespace

Eigen::Index StateSpace::output_index(const std::string& name) const {
  std::string all;
  for (std::size_t i = 0; i < output_names.size(); ++i) {
    if (output_names[i] == name) return static_cast<Eigen::Index>(i);
    all += (i ? ", " : "") + output_names[i];
  }
  fail_input("dynamics::StateSpace", "output '" + name + "' is not one of " + all);
}

void StateSpace::validate(const char* where) const {
  const Eigen::Index n = a.rows();
  if (n < 1 || a.cols() != n) fail_input(where, "A must be square with at least one state");
  if (b.rows() != n || b.cols() < 1) fail_input(where, "B must have one row per state");
  if (c.cols() != n || c.rows() < 1) fail_input(where, "C must have one column per state");
  if (d.rows() != c.rows() || d.cols() != b.cols()) fail_input(where, "D must be outputs x inputs");
  if (static_cast<Eigen::Index>(output_names.size()) != c.rows())
    fail_input(where, "output_names must name every output row");
  if (!all_finite(a) || !all_finite(b) || !all_finite(c) || !all_finite(d))
    fail_input(where, "every entry of A, B, C, D must be finite");
}

void ChainParameters::validate(const char* where) const {
  if (masses_kg.empty()) fail_input(where, "masses_kg must hold at least one mass");
  if (springs_n_per_m.size() + 1 != masses_kg.size())
    fail_input(where, "springs_n_per_m has " + std::to_string(springs_n_per_m.size()) +
                          " springs for " + std::to_string(masses_kg.size()) +
                          " masses; a chain needs masses - 1");
  if (!dampers_n_s_per_m.empty() && dampers_n_s_per_m.size() != springs_n_per_m.size())
    fail_input(where, "dampers_n_s_per_m must be empty or hold one damper per spring");
  for (std::size_t i = 0; i < masses_kg.size(); ++i)
    require_positive(where, idx("masses_kg", i), masses_kg[i], "kg");
  for (std::size_t i = 0; i < springs_n_per_m.size(); ++i)
    require_positive(where, idx("springs_n_per_m", i), springs_n_per_m[i], "N/m");
  for (std::size_t i = 0; i < dampers_n_s_per_m.size(); ++i)
    require_non_negative(where, idx("dampers_n_s_per_m", i), dampers_n_s_per_m[i], "N s/m");
}

StateSpace n_mass_chain(const ChainParameters& chain) {
  chain.validate("dynamics::n_mass_chain");
  const Eigen::Index n = static_cast<Eigen::Index>(chain.masses_kg.size());
  StateSpace s;
  s.a = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  s.b = Eigen::MatrixXd::Zero(2 * n, 1);
  s.c = Eigen::MatrixXd::Zero(n + 1, 2 * n);
  s.d = Eigen::MatrixXd::Zero(n + 1, 1);
  for (Eigen::Index i = 0; i < n; ++i) {
    s.a(2 * i, 2 * i + 1) = 1.0;
    s.c(i, 2 * i) = 1.0;
    s.state_names.push_back("x" + std::to_string(i + 1) + "_m");
    s.state_names.push_back("v" + std::to_string(i + 1) + "_m_s");
    s.output_names.push_back("x" + std::to_string(i + 1) + "_m");
  }
  // Element j joins masses j and j + 1: force k (x_{j+1} - x_j) + c (v_{j+1} - v_j) on mass j.
  for (Eigen::Index j = 0; j + 1 < n; ++j) {
    const double k = chain.springs_n_per_m[j];
    const double c = chain.dampers_n_s_per_m.empty() ? 0.0 : chain.dampers_n_s_per_m[j];
    for (int side = 0; side < 2; ++side) {
      const Eigen::Index me = j + side, other = j + 1 - side;
      const double inv_m = 1.0 / chain.masses_kg[me];
      s.a(2 * me + 1, 2 * me) -= k * inv_m;
      s.a(2 * me + 1, 2 * other) += k * inv_m;
      s.a(2 * me + 1, 2 * me + 1) -= c * inv_m;
      s.a(2 * me + 1, 2 * other + 1) += c * inv_m;
    }
  }
  s.b(1, 0) = 1.0 / chain.masses_kg[0];
  s.d(n, 0) = 1.0;
  s.output_names.push_back("force_n");
  return s;
}

StateSpace two_mass(const TwoMassModel& model) {
  model.validate("dynamics::two_mass");
  return n_mass_chain({{model.m1_kg, model.m2_kg}, {model.k_n_per_m}, {}});
}

StateSpace mode_sum_axis(const AxisModel& model) {
  model.validate("dynamics::mode_sum_axis");
  StateSpace s;
  s.output_names = {"x_m"};
  const Eigen::Index m = static_cast<Eigen::Index>(model.modes.size());
  if (m == 0) {
    s.a = Eigen::MatrixXd::Zero(1, 1);
    s.b = Eigen::MatrixXd::Zero(1, 1);
    s.c = Eigen::MatrixXd::Zero(1, 1);
    s.d = Eigen::MatrixXd::Ones(1, 1);
    s.state_names = {"unused"};
    return s;
  }
  s.a = Eigen::MatrixXd::Zero(2 * m, 2 * m);
  s.b = Eigen::MatrixXd::Zero(2 * m, 1);
  s.c = Eigen::MatrixXd::Zero(1, 2 * m);
  s.d = Eigen::MatrixXd::Zero(1, 1);
  for (Eigen::Index i = 0; i < m; ++i) {
    const AxisMode& am = model.modes[i];
    const double w = rad_per_s(am.frequency_hz);
    s.a(2 * i, 2 * i + 1) = 1.0;
    s.a(2 * i + 1, 2 * i) = -w * w;
    s.a(2 * i + 1, 2 * i + 1) = -2.0 * am.zeta * w;
    s.b(2 * i + 1, 0) = 1.0;
    s.c(0, 2 * i) = am.participation * w * w;
    if (model.form == ModeForm::kSpringDamper)
      s.c(0, 2 * i + 1) = am.participation * 2.0 * am.zeta * w;
    s.state_names.push_back("q" + std::to_string(i + 1));
    s.state_names.push_back("q" + std::to_string(i + 1) + "_dot");
  }
  return s;
}

std::vector<double> chain_natural_frequencies_hz(const ChainParameters& chain) {
  chain.validate("dynamics::chain_natural_frequencies_hz");
  const Eigen::Index n = static_cast<Eigen::Index>(chain.masses_kg.size());
  Eigen::MatrixXd mass = Eigen::MatrixXd::Zero(n, n), stiff = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) mass(i, i) = chain.masses_kg[i];
  for (Eigen::Index j = 0; j + 1 < n; ++j) {
    const double k = chain.springs_n_per_m[j];
    stiff(j, j) += k;
    stiff(j + 1, j + 1) += k;
    stiff(j, j + 1) -= k;
    stiff(j + 1, j) -= k;
  }
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(stiff, mass);
  std::vector<double> out;
  for (Eigen::Index i = 0; i < n; ++i)
    out.push_back(std::sqrt(std::max(0.0, es.eigenvalues()(i))) / (2.0 * std::numbers::pi));
  std::sort(out.begin(), out.end());
  return out;
}

DiscreteStateSpace discretize(const StateSpace& model, double dt_s) {
  constexpr const char* kWhere = "dynamics::discretize";
  model.validate(kWhere);
  require_positive(kWhere, "dt_s", dt_s, "s");
  const Eigen::Index n = model.states(), m = model.inputs();
  // Augmented [x; u; du/dt] with du/dt constant over the step (first-order hold); with
  // du/dt = 0 it is the zero-order hold.
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(n + 2 * m, n + 2 * m);
  aug.topLeftCorner(n, n) = model.a;
  aug.block(0, n, n, m) = model.b;
  aug.block(n, n + m, m, m) = Eigen::MatrixXd::Identity(m, m);
  const Eigen::MatrixXd e = (aug * dt_s).exp();
  DiscreteStateSpace out;
  out.phi = e.topLeftCorner(n, n);
  out.gamma0 = e.block(0, n, n, m);
  out.gamma1 = e.block(0, n + m, n, m) / dt_s;  // multiplies the increment over the step
  out.c = model.c;
  out.d = model.d;
  out.dt_s = dt_s;
  return out;
}

std::vector<std::complex<double>> poles(const StateSpace& model) {
  model.validate("dynamics::poles");
  Eigen::EigenSolver<Eigen::MatrixXd> es(model.a, false);
  const Eigen::VectorXcd ev = es.eigenvalues();
  return {ev.data(), ev.data() + ev.size()};
}

std::vector<ModalPole> modal_poles(const std::vector<std::complex<double>>& z, double dt_s) {
  require_positive("dynamics::modal_poles", "dt_s", dt_s, "s");
  std::vector<ModalPole> out;
  for (const std::complex<double>& p : z) {
    if (std::abs(p) < 1e-300 || p.imag() < 0.0) continue;
    ModalPole mp;
    mp.s = std::log(p) / dt_s;
    const double mag = std::abs(mp.s);
    mp.frequency_hz = mag / (2.0 * std::numbers::pi);
    mp.zeta = mag > 0 ? -mp.s.real() / mag : 1.0;
    out.push_back(mp);
  }
  std::sort(out.begin(), out.end(),
            [](const ModalPole& x, const ModalPole& y) { return x.frequency_hz < y.frequency_hz; });
  return out;
}

std::complex<double> frequency_response(const StateSpace& model, Eigen::Index output,
                                        Eigen::Index input, double frequency_hz) {
  constexpr const char* kWhere = "dynamics::frequency_response";
  model.validate(kWhere);
  require_non_negative(kWhere, "frequency_hz", frequency_hz, "Hz");
  if (output < 0 || output >= model.outputs() || input < 0 || input >= model.inputs())
    fail_input(kWhere, "output " + std::to_string(output) + " / input " + std::to_string(input) +
                           " out of range");
  const std::complex<double> jw(0.0, rad_per_s(frequency_hz));
  const Eigen::Index n = model.states();
  const Eigen::MatrixXcd m =
      jw * Eigen::MatrixXcd::Identity(n, n) - model.a.cast<std::complex<double>>();
  const Eigen::VectorXcd x =
      m.partialPivLu().solve(model.b.col(input).cast<std::complex<double>>());
  return (model.c.row(output).cast<std::complex<double>>() * x)(0) + model.d(output, input);
}

StateSpaceResponse simulate(const DiscreteStateSpace& model, const std::vector<double>& u,
                            Hold hold) {
  constexpr const char* kWhere = "dynamics::simulate(state space)";
  if (model.gamma0.cols() != 1) fail_input(kWhere, "the model must have exactly one input");
  if (u.empty()) fail_input(kWhere, "the command u is empty");
  for (std::size_t k = 0; k < u.size(); ++k) require_finite(kWhere, idx("u", k), u[k]);
  const Eigen::Index n = model.phi.rows(), p = model.c.rows();
  StateSpaceResponse out;
  out.dt_s = model.dt_s;
  out.outputs.assign(p, std::vector<double>(u.size()));
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), xn(n);
  for (std::size_t k = 0; k < u.size(); ++k) {
    for (Eigen::Index o = 0; o < p; ++o)
      out.outputs[o][k] = model.c.row(o).dot(x) + model.d(o, 0) * u[k];
    if (k + 1 == u.size()) break;
    xn.noalias() = model.phi * x + model.gamma0.col(0) * u[k];
    if (hold == Hold::kFirst) xn.noalias() += model.gamma1.col(0) * (u[k + 1] - u[k]);
    x.swap(xn);
  }
  return out;
}

}  // namespace quell::dynamics
