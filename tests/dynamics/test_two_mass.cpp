// The two-mass model of the report's FIG. 25: its modes, the closed-form piecewise-constant
// simulation against an independent fine-step RK4 integration, and conservation laws.
#include <cmath>
#include <complex>
#include <random>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "quell/dynamics/two_mass.hpp"

using namespace quell::dynamics;
using ::testing::HasSubstr;

namespace {

// Fourth-order Runge-Kutta on the physical equations m1 x1'' = u - k (x1 - x2),
// m2 x2'' = k (x1 - x2): an independent path to the same response.
TwoMassState rk4(const TwoMassModel& m, const ForceHistory& f, double t_end, double h) {
  auto deriv = [&](const TwoMassState& s, double u) {
    const double spring = m.k_n_per_m * (s.x1_m - s.x2_m);
    return TwoMassState{s.v1_m_s, (u - spring) / m.m1_kg, s.v2_m_s, spring / m.m2_kg};
  };
  auto add = [](const TwoMassState& a, const TwoMassState& b, double c) {
    return TwoMassState{a.x1_m + c * b.x1_m, a.v1_m_s + c * b.v1_m_s, a.x2_m + c * b.x2_m,
                        a.v2_m_s + c * b.v2_m_s};
  };
  TwoMassState s;
  double t = 0;
  // Steps end exactly on every switch so the force is constant within a step.
  std::vector<double> marks;
  for (const auto& sw : f.switches)
    if (sw.time_s < t_end) marks.push_back(sw.time_s);
  marks.push_back(t_end);
  for (double mark : marks) {
    const auto steps = static_cast<int>(std::ceil((mark - t) / h));
    const double dt = steps > 0 ? (mark - t) / steps : 0.0;
    for (int i = 0; i < steps; ++i) {
      const double u = f.at(t + 0.5 * dt);
      const TwoMassState k1 = deriv(s, u), k2 = deriv(add(s, k1, dt / 2), u),
                         k3 = deriv(add(s, k2, dt / 2), u), k4 = deriv(add(s, k3, dt), u);
      s = add(add(add(add(s, k1, dt / 6), k2, dt / 3), k3, dt / 3), k4, dt / 6);
      t += dt;
    }
    t = mark;
  }
  return s;
}

}  // namespace

TEST(TwoMass, FlexibleModeOfTheReportsBenchmark) {
  const TwoMassModel m;  // m1 = m2 = k = 1: w = sqrt(2) rad/s = 0.225 Hz (report, FIG. 27)
  EXPECT_DOUBLE_EQ(m.flexible_omega_rad_s(), std::sqrt(2.0));
  EXPECT_NEAR(m.flexible_frequency_hz(), 0.225, 5e-4);
  const TwoMassModel n{2.0, 3.0, 7.0};
  EXPECT_DOUBLE_EQ(n.flexible_omega_rad_s(), std::sqrt(7.0 * 5.0 / 6.0));
  EXPECT_DOUBLE_EQ(n.step_vibration_m(-4.0), 4.0 / (2.0 * 7.0 * 5.0 / 6.0));
}

TEST(TwoMass, ClosedFormMatchesRk4OnRandomForceHistories) {
  const unsigned seed = 20261214;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> mass(0.3, 3.0), stiff(0.5, 20.0), force(-2.0, 2.0),
      gap(0.05, 1.5);
  for (int c = 0; c < 20; ++c) {
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(c));
    const TwoMassModel m{mass(rng), mass(rng), stiff(rng)};
    ForceHistory f;
    double t = 0;
    for (int i = 0; i < 6; ++i) {
      f.switches.push_back({t, force(rng)});
      t += gap(rng);
    }
    const TwoMassState exact = simulate_to(m, f, t + 0.7);
    const TwoMassState num = rk4(m, f, t + 0.7, 1e-3);
    // RK4 at h = 1e-3 (w h <= 0.01) is good to about 1e-10 here.
    EXPECT_NEAR(exact.x1_m, num.x1_m, 1e-8);
    EXPECT_NEAR(exact.x2_m, num.x2_m, 1e-8);
    EXPECT_NEAR(exact.v1_m_s, num.v1_m_s, 1e-8);
    EXPECT_NEAR(exact.v2_m_s, num.v2_m_s, 1e-8);
  }
}

TEST(TwoMass, FreeMotionConservesMomentumAndEnergy) {
  const TwoMassModel m{1.5, 0.5, 3.0};
  const TwoMassState s0{0.1, 0.3, -0.2, -0.4};
  auto momentum = [&](const TwoMassState& s) { return m.m1_kg * s.v1_m_s + m.m2_kg * s.v2_m_s; };
  auto energy = [&](const TwoMassState& s) {
    const double q = s.x1_m - s.x2_m;
    return 0.5 *
           (m.m1_kg * s.v1_m_s * s.v1_m_s + m.m2_kg * s.v2_m_s * s.v2_m_s + m.k_n_per_m * q * q);
  };
  for (double t : {0.3, 2.0, 17.5}) {
    const TwoMassState s = advance(m, s0, 0.0, t);
    EXPECT_NEAR(momentum(s), momentum(s0), 1e-14);
    EXPECT_NEAR(energy(s), energy(s0), 1e-14);
    EXPECT_NEAR(stretch_amplitude_m(m, s, 0.0), stretch_amplitude_m(m, s0, 0.0), 1e-14);
  }
  // Splitting a constant-force piece changes nothing (the closed form is exact).
  const TwoMassState once = advance(m, s0, 0.7, 2.5);
  const TwoMassState twice = advance(m, advance(m, s0, 0.7, 1.1), 0.7, 1.4);
  EXPECT_NEAR(once.x1_m, twice.x1_m, 1e-14);
  EXPECT_NEAR(once.v2_m_s, twice.v2_m_s, 1e-14);
}

TEST(TwoMass, UnshapedStepAndBangBangResidualMatchTheVibrationVector) {
  const TwoMassModel m{1.0, 2.0, 5.0};
  const double w = m.flexible_omega_rad_s();
  // A step of 3 N at rest rings with the static stretch as amplitude.
  const TwoMassState after_step = simulate_to(m, {{{0.0, 3.0}}}, 4.2);
  EXPECT_NEAR(stretch_amplitude_m(m, after_step, 3.0), m.step_vibration_m(3.0), 1e-14);
  // Rigid-body bang-bang [1, -2, 1] at 0, T, 2T: the centre of mass ends at rest at
  // u T^2 / M, and the stretch rings with |sum A_i exp(i w t_i)| step vibrations.
  const double T = 1.3;
  const ForceHistory bb{{{0.0, 1.0}, {T, -1.0}, {2 * T, 0.0}}};
  const TwoMassState end = simulate_to(m, bb, 2 * T + 0.9);
  const double mt = m.total_mass_kg();
  EXPECT_NEAR((m.m1_kg * end.v1_m_s + m.m2_kg * end.v2_m_s) / mt, 0.0, 1e-14);
  const double xc = (m.m1_kg * end.x1_m + m.m2_kg * end.x2_m) / mt;
  EXPECT_NEAR(xc, T * T / mt, 1e-14);
  const double v = std::abs(1.0 - 2.0 * std::polar(1.0, w * T) + std::polar(1.0, 2 * w * T));
  EXPECT_NEAR(stretch_amplitude_m(m, end, 0.0), v * m.step_vibration_m(1.0), 1e-14);
}

TEST(TwoMass, SampledResponseAgreesWithSimulateTo) {
  const TwoMassModel m{1.0, 1.0, 1.0};
  const ForceHistory f{{{0.0, 1.0}, {1.0, -1.0}, {2.5, 0.0}}};
  const TwoMassResponse r = simulate_two_mass(m, f, 3.05, 0.1);
  ASSERT_EQ(r.t_s.size(), 32u);
  EXPECT_DOUBLE_EQ(r.t_s.back(), 3.05);
  for (std::size_t k = 0; k < r.t_s.size(); k += 7) {
    const TwoMassState s = simulate_to(m, f, r.t_s[k]);
    EXPECT_NEAR(r.x1_m[k], s.x1_m, 1e-13);
    EXPECT_NEAR(r.v2_m_s[k], s.v2_m_s, 1e-13);
    EXPECT_DOUBLE_EQ(r.force_n[k], f.at(r.t_s[k]));
  }
}

TEST(TwoMass, RejectsBadInputNamingTheParameter) {
  const TwoMassModel bad{1.0, -2.0, 1.0};
  try {
    simulate_to(bad, {}, 1.0);
    FAIL() << "negative mass accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("m2_kg = -2 kg must be finite and > 0"));
  }
  const ForceHistory backwards{{{1.0, 1.0}, {0.5, 0.0}}};
  try {
    simulate_to(TwoMassModel{}, backwards, 1.0);
    FAIL() << "switches out of order accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("switches[1].time_s = 0.5 s must be >="));
  }
  EXPECT_THROW(simulate_two_mass(TwoMassModel{}, {}, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(simulate_two_mass(TwoMassModel{}, {}, -1.0, 0.1), std::invalid_argument);
  EXPECT_THROW(simulate_to(TwoMassModel{1.0, 1.0, NAN}, {}, 1.0), std::invalid_argument);
}
