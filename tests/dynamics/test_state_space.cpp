// State-space models from parameters (toolbox NMASSSYS / TWOMASS): closed-form frequencies,
// the two-mass state space against the closed-form simulator of dynamics/two_mass.hpp, the
// mode-sum axis against AxisSimulator, and frequency responses against closed forms.
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "quell/dynamics/simulate.hpp"
#include "quell/dynamics/state_space.hpp"
#include "quell/dynamics/two_mass.hpp"

using namespace quell::dynamics;
using ::testing::HasSubstr;

namespace {
std::vector<double> pole_frequencies_hz(const StateSpace& s) {
  std::vector<double> f;
  for (const auto& p : poles(s))
    if (p.imag() >= 0) f.push_back(std::abs(p) / (2 * std::numbers::pi));
  std::sort(f.begin(), f.end());
  return f;
}
}  // namespace

TEST(StateSpace, TwoMassPolesAreTheClosedFormFrequency) {
  // w = sqrt(k (m1 + m2) / (m1 m2)): m1 = 2, m2 = 3, k = 60 -> sqrt(50) rad/s.
  const TwoMassModel m{2.0, 3.0, 60.0};
  const StateSpace s = two_mass(m);
  const auto f = pole_frequencies_hz(s);
  ASSERT_GE(f.size(), 2u);  // the double rigid-body pole at 0 and the flexible pair
  EXPECT_NEAR(f.back(), std::sqrt(50.0) / (2 * std::numbers::pi), 1e-12);
  EXPECT_NEAR(f.back(), m.flexible_frequency_hz(), 1e-12);
  EXPECT_NEAR(f.front(), 0.0, 1e-6);
}

TEST(StateSpace, ThreeEqualMassesHaveSqrtOneAndSqrtThree) {
  // Equal masses m and springs k: w^2 = 0, k/m, 3 k/m (closed form of the free chain).
  const ChainParameters c{{2.0, 2.0, 2.0}, {50.0, 50.0}, {}};
  const auto f = pole_frequencies_hz(n_mass_chain(c));
  const double w0 = std::sqrt(50.0 / 2.0) / (2 * std::numbers::pi);
  ASSERT_GE(f.size(), 3u);
  EXPECT_NEAR(f[f.size() - 2], w0, 1e-10);
  EXPECT_NEAR(f.back(), std::sqrt(3.0) * w0, 1e-10);
  // The generalised eigenproblem K x = w^2 M x, built independently, agrees.
  const auto g = chain_natural_frequencies_hz(c);
  ASSERT_EQ(g.size(), 3u);
  EXPECT_NEAR(g[0], 0.0, 1e-6);
  EXPECT_NEAR(g[1], w0, 1e-10);
  EXPECT_NEAR(g[2], std::sqrt(3.0) * w0, 1e-10);
}

TEST(StateSpace, RandomChainsMatchTheGeneralisedEigenproblem) {
  const unsigned seed = 20261214;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> mass(0.2, 5.0), spring(10.0, 1000.0);
  for (int trial = 0; trial < 50; ++trial) {
    ChainParameters c;
    const int n = 2 + trial % 5;
    for (int i = 0; i < n; ++i) c.masses_kg.push_back(mass(rng));
    for (int i = 0; i + 1 < n; ++i) c.springs_n_per_m.push_back(spring(rng));
    const auto f = pole_frequencies_hz(n_mass_chain(c));
    const auto g = chain_natural_frequencies_hz(c);
    for (std::size_t i = 1; i < g.size(); ++i)
      EXPECT_NEAR(f[f.size() - g.size() + i], g[i], 1e-8 * g[i])
          << "seed " << seed << " trial " << trial;
  }
}

TEST(StateSpace, TwoMassZeroOrderHoldMatchesTheClosedFormSimulator) {
  // A piecewise-constant force on the servo grid: the ZOH discretisation is exact, and so is
  // dynamics/two_mass.hpp's closed form: two independent paths.
  const TwoMassModel m{1.5, 0.5, 40.0};
  const double dt = 0.01;
  std::vector<double> u(400, 0.0);
  ForceHistory h;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> force(-3.0, 3.0);
  for (std::size_t k = 0; k < 40; ++k) {
    const double f = force(rng);
    h.switches.push_back({static_cast<double>(k) * 0.1, f});
    for (std::size_t j = 0; j < 10; ++j) u[k * 10 + j] = f;
  }
  const auto r = simulate(discretize(two_mass(m), dt), u, Hold::kZero);
  const TwoMassResponse ref = simulate_two_mass(m, h, 3.99, dt);
  double worst = 0.0;
  for (std::size_t k = 0; k < ref.t_s.size(); ++k) {
    worst = std::max(worst, std::abs(r.outputs[0][k] - ref.x1_m[k]));
    worst = std::max(worst, std::abs(r.outputs[1][k] - ref.x2_m[k]));
    EXPECT_DOUBLE_EQ(r.outputs[2][k], u[k]);  // actuator effort output
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(StateSpace, ModeSumAxisFirstOrderHoldMatchesAxisSimulator) {
  const AxisModel axis{{{1.0, 0.05, 0.7}, {3.3, 0.02, 0.3}}, ModeForm::kSpringDamper};
  const double dt = 0.004;
  quell::Signal cmd{0.0, dt, {}};
  for (int k = 0; k < 1000; ++k)
    cmd.values.push_back(std::sin(0.01 * k) * std::min(1.0, k / 300.0));
  const quell::Signal ref = quell::dynamics::simulate(axis, cmd);
  // AxisSimulator starts at rest on the first command (0 here): the same initial state.
  const auto r = simulate(discretize(mode_sum_axis(axis), dt), cmd.values, Hold::kFirst);
  for (std::size_t k = 0; k < cmd.size(); ++k) EXPECT_NEAR(r.outputs[0][k], ref.values[k], 1e-12);
}

TEST(StateSpace, FrequencyResponseOfAModeIsTheSecondOrderClosedForm) {
  const AxisModel axis{{{2.0, 0.1, 1.0}}, ModeForm::kSpringOnly};
  const StateSpace s = mode_sum_axis(axis);
  for (double f : {0.0, 0.5, 2.0, 7.0}) {
    const double w = 2 * std::numbers::pi * 2.0, x = 2 * std::numbers::pi * f;
    const std::complex<double> jw(0, x);
    const std::complex<double> expect = w * w / (jw * jw + 2 * 0.1 * w * jw + w * w);
    EXPECT_NEAR(std::abs(frequency_response(s, 0, 0, f) - expect), 0.0, 1e-12) << f;
  }
}

TEST(StateSpace, DampedChainPolesHaveTheDampingOfTheModalEquation) {
  // Two masses m, one spring k and damper c: stretch q'' + (c / mu) q' + (k / mu) q = 0 with
  // mu = m1 m2 / (m1 + m2): zeta = c / (2 sqrt(k mu)).
  const ChainParameters c{{1.0, 3.0}, {30.0}, {1.2}};
  const double mu = 0.75, zeta = 1.2 / (2 * std::sqrt(30.0 * mu));
  std::complex<double> osc;
  for (const auto& p : poles(n_mass_chain(c)))
    if (p.imag() > 0) osc = p;
  EXPECT_NEAR(std::abs(osc), std::sqrt(30.0 / mu), 1e-10);
  EXPECT_NEAR(-osc.real() / std::abs(osc), zeta, 1e-12);
}

TEST(StateSpace, RejectsBadParameters) {
  EXPECT_THAT(
      [] {
        n_mass_chain({{1.0, 1.0}, {}, {}});
      },
      testing::ThrowsMessage<std::invalid_argument>(HasSubstr("masses - 1")));
  EXPECT_THAT(
      [] {
        n_mass_chain({{1.0, -2.0}, {3.0}, {}});
      },
      testing::ThrowsMessage<std::invalid_argument>(HasSubstr("masses_kg[1] = -2")));
  EXPECT_THAT(
      [] {
        n_mass_chain({{1.0, 2.0}, {3.0}, {-1.0}});
      },
      testing::ThrowsMessage<std::invalid_argument>(HasSubstr("dampers_n_s_per_m[0]")));
  EXPECT_THAT([] { discretize(two_mass({}), 0.0); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("dt_s = 0")));
  EXPECT_THAT([] { (void)two_mass({}).output_index("x9_m"); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("x1_m, x2_m, force_n")));
}
