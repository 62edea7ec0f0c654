// MDSIZER / MDSIZERJ (profiles/pulse_move.hpp): pulse moves against MoveProfile, the rounding of
// the delay with the scaled pulse, and a vibration-cancelling pulse that stays cancelling at every
// distance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include "quell/profiles/profile.hpp"
#include "quell/profiles/pulse_move.hpp"
#include "simulated_residual.hpp"

namespace {

using quell::profiles::MoveProfile;
using quell::profiles::PulseKind;

// Toolbox: "For an AccSeq [1 1 1 ... 1 1 1], mdsizera generates a trapezoidal velocity profile."
// m = 20 ones at T = 0.01 s: a = 1, t1 = 0.2 s, V1 = 0.2 m/s; D = 0.5 m gives nd = 250 exactly.
TEST(PulseMove, OnesAreATrapezoid) {
  const double dt = 0.01;
  const std::vector<double> ones(20, 1.0);
  const auto m = quell::profiles::pulse_move(0.5, ones, PulseKind::kAcceleration, dt);
  EXPECT_EQ(m.delay_samples, 250u);
  EXPECT_NEAR(m.scale, 1.0, 1e-12);
  const auto p = MoveProfile::trapezoidal(0.5, 0.2, 1.0);  // t1 = 0.2, t2 = 2.5
  ASSERT_EQ(m.position_m.size(), 271u);
  for (std::size_t k = 0; k < m.position_m.size(); ++k) {
    const auto s = p.at(static_cast<double>(k) * dt);
    ASSERT_NEAR(m.position_m[k], s.position_m, 1e-12) << k;
    ASSERT_NEAR(m.velocity_m_s[k], s.velocity_m_s, 1e-12) << k;
  }
  EXPECT_NEAR(m.duration_s(), p.duration_s(), 1e-12);
}

// "For a JerkSeq [1 0 0 ... 0 0 -1], mdsizer generates a trapezoid velocity profile" (in
// acceleration; an S-curve in velocity): jerk 1 for one sample, acceleration ramps to T, holds,
// ramps down in the last sample.
TEST(PulseMove, JerkPairIsAnSCurve) {
  const double dt = 0.1;
  std::vector<double> jerk(10, 0.0);
  jerk.front() = 1.0;
  jerk.back() = -1.0;
  // a = 0.1 m/s^2 (t0 = 0.1 s), pulse 1 s long: t1 = 0.9 s, V1 = a t1 = 0.09 m/s; D = 0.27 m:
  // nd = 0.27 / (0.1 * 0.09) = 30.
  const auto m = quell::profiles::pulse_move(0.27, jerk, PulseKind::kJerk, dt);
  EXPECT_EQ(m.delay_samples, 30u);
  const auto p = MoveProfile::s_curve(0.27, 0.09, 0.1, 1.0);
  for (std::size_t k = 0; k < m.position_m.size(); ++k) {
    const auto s = p.at(static_cast<double>(k) * dt);
    ASSERT_NEAR(m.position_m[k], s.position_m, 1e-12) << k;
    ASSERT_NEAR(m.acceleration_m_s2[k], s.acceleration_m_s2, 1e-12) << k;
  }
}

// Distances that are not a whole delay: nd rounded up, pulse scaled down, D reached exactly, at
// rest; very short moves overlap the two pulses (nd = 1).
TEST(PulseMove, RoundsTheDelayUpAndScalesThePulse) {
  constexpr std::uint32_t kSeed = 4;
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int c = 0; c < 50; ++c) {
    std::vector<double> pulse(1 + c % 17);
    for (double& p : pulse) p = 0.2 + u(rng);
    const double d = std::pow(10.0, -4 + 4 * u(rng)), dt = 1e-3 * (1 + 9 * u(rng));
    const auto m = quell::profiles::pulse_move(d, pulse, PulseKind::kAcceleration, dt);
    SCOPED_TRACE("seed 4 case " + std::to_string(c));
    EXPECT_LE(m.scale, 1.0 + 1e-12);
    // Running sums over n samples: rounding grows like n eps.
    const double n = static_cast<double>(m.held.size());
    EXPECT_NEAR(m.position_m.back(), d, 1e-15 * n * d);
    EXPECT_NEAR(m.velocity_m_s.back(), 0.0, 1e-15 * n * m.velocity_m_s[m.held.size() / 2]);
    // nd - 1 would have needed a pulse larger than given.
    double v1 = 0;
    for (double p : pulse) v1 += p * dt;
    if (m.delay_samples > 1) {
      EXPECT_GT(d / (static_cast<double>(m.delay_samples - 1) * dt * v1), 1.0);
    }
  }
}

// A pulse with built-in cancellation: ones for exactly one period of a 2 Hz mode (the trapezoid's
// m1 = 1). Every distance leaves no vibration, predicted and simulated.
TEST(PulseMove, CancellingPulseCancelsAtEveryDistance) {
  const double f = 2.0, dt = 0.005;
  const std::vector<double> ones(100, 1.0);  // 0.5 s = 1 / f
  for (double d : {0.01, 0.3, 1.234, 7.0}) {
    const auto m = quell::profiles::pulse_move(d, ones, PulseKind::kAcceleration, dt);
    const double r = quell::profiles::residual_vibration(m.decompose(), m.duration_s(),
                                                         m.peak_acceleration_m_s2(), f, 0.0);
    EXPECT_LT(r, 1e-12) << "D = " << d;
    // Off the mode it rings; the prediction equals the simulation (fine sampling of the exact
    // piecewise-quadratic position).
    const double sub = 100;
    const auto n = static_cast<std::size_t>(m.held.size() * sub);
    const auto cmd = [&](std::size_t k) {
      const std::size_t s = std::min(m.held.size() - 1, static_cast<std::size_t>(k / sub));
      const double tau = (static_cast<double>(k) / sub - static_cast<double>(s)) * dt;
      if (k >= n) return m.position_m.back();
      return m.position_m[s] + m.velocity_m_s[s] * tau + 0.5 * m.held[s] * tau * tau;
    };
    const double predicted = quell::profiles::residual_vibration(
        m.decompose(), m.duration_s(), m.peak_acceleration_m_s2(), 2.7, 0.05);
    const double simulated = quell_test::simulated_residual(
        cmd, n, m.duration_s(), d, m.peak_acceleration_m_s2(), 2.7, 0.05, dt / sub);
    EXPECT_NEAR(simulated, predicted, 1e-6 * std::max(predicted, 0.01)) << "D = " << d;
  }
}

TEST(PulseMove, RejectsBadPulses) {
  const std::vector<double> ok{1.0, 1.0};
  EXPECT_THROW(quell::profiles::pulse_move(0.0, ok, PulseKind::kAcceleration, 0.01),
               std::invalid_argument);
  EXPECT_THROW(quell::profiles::pulse_move(1.0, ok, PulseKind::kAcceleration, -1.0),
               std::invalid_argument);
  EXPECT_THROW(quell::profiles::pulse_move(1.0, {}, PulseKind::kAcceleration, 0.01),
               std::invalid_argument);
  const std::vector<double> backwards{-1.0, -1.0};
  EXPECT_THROW(quell::profiles::pulse_move(1.0, backwards, PulseKind::kAcceleration, 0.01),
               std::invalid_argument);
  try {
    quell::profiles::pulse_move(1.0, ok, PulseKind::kJerk, 0.01);  // sums to 2
    FAIL() << "a jerk pulse that does not return the acceleration to 0 was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sum to 0"), std::string::npos) << e.what();
  }
  const std::vector<double> nan_pulse{1.0, std::nan("")};
  EXPECT_THROW(quell::profiles::pulse_move(1.0, nan_pulse, PulseKind::kAcceleration, 0.01),
               std::invalid_argument);
}

}  // namespace
