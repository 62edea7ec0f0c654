// Time-optimal moves from a torque-speed curve (profiles/torque_speed.hpp, report FIG. 67):
// constant torque is the trapezoid, a falling curve is followed exactly (dw/dt = a(w)), the move
// is faster than any constant-acceleration move within the curve and equals a brute-force
// phase-plane integration, and shaping it removes the vibration.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "quell/profiles/profile.hpp"
#include "quell/profiles/torque_speed.hpp"
#include "simulated_residual.hpp"

namespace {

using quell::profiles::TorqueLimitedMove;
using quell::profiles::TorqueSpeedCurve;

// A stepper-like pull-out curve: 0.5 N m up to 20 rad/s, falling to 0.1 N m at 100 rad/s.
const TorqueSpeedCurve kCurve{{0.0, 20.0, 50.0, 100.0}, {0.5, 0.5, 0.25, 0.1}};
constexpr double kInertia = 1e-3;  // kg m^2

double accel_limit(double w) {
  const auto& s = kCurve.speed_rad_s;
  const auto& q = kCurve.torque_n_m;
  for (std::size_t i = 1; i < s.size(); ++i)
    if (w <= s[i])
      return (q[i - 1] + (w - s[i - 1]) / (s[i] - s[i - 1]) * (q[i] - q[i - 1])) / kInertia;
  return q.back() / kInertia;
}

TEST(TorqueSpeed, ConstantTorqueIsTheTrapezoid) {
  const TorqueSpeedCurve flat{{0.0, 100.0}, {0.2, 0.2}};  // a = 200 rad/s^2
  for (double d : {100.0, 10.0}) {  // long (cruise at 50) and short (triangle) moves
    const TorqueLimitedMove m(d, flat, kInertia, 50.0);
    const auto p = quell::profiles::MoveProfile::trapezoidal(d, 50.0, 200.0);
    EXPECT_NEAR(m.duration_s(), p.duration_s(), 1e-12);
    for (int k = 0; k <= 100; ++k) {
      const double t = p.duration_s() * k / 100.0;
      double x = 0, w = 0;
      m.at(t, x, w);
      EXPECT_NEAR(x, p.at(t).position_m, 1e-9 * d) << "D = " << d << " t = " << t;
      EXPECT_NEAR(w, p.at(t).velocity_m_s, 1e-9 * 50) << "D = " << d << " t = " << t;
    }
  }
}

TEST(TorqueSpeed, FollowsTheCurveExactly) {
  const TorqueLimitedMove m(60.0, kCurve, kInertia, 90.0);
  EXPECT_DOUBLE_EQ(m.peak_speed_rad_s(), 90.0);
  const double h = 1e-6;
  for (int k = 1; k < 200; ++k) {
    const double t = m.duration_s() * k / 200.0;
    double x0, w0, xm, wm, xp, wp;
    m.at(t, x0, w0);
    m.at(t - h, xm, wm);
    m.at(t + h, xp, wp);
    EXPECT_NEAR((xp - xm) / (2 * h), w0, 1e-5 * 90) << "t = " << t;
    const double dw = (wp - wm) / (2 * h);
    if (std::abs(dw) > 1e-3) {  // accelerating or braking at the curve's limit
      EXPECT_NEAR(std::abs(dw), accel_limit(w0), 1e-4 * accel_limit(0)) << "t = " << t;
    }
  }
  double x_end, w_end;
  m.at(m.duration_s(), x_end, w_end);
  EXPECT_EQ(x_end, 60.0);
  EXPECT_EQ(w_end, 0.0);
}

// Independent integration: accelerate at the limit by RK4 in time (step 1e-6 s) until half the
// distance (the braking half mirrors it) or w_max, then cruise.
TEST(TorqueSpeed, IsTimeOptimal) {
  for (double d : {3.0, 60.0}) {
    const TorqueLimitedMove m(d, kCurve, kInertia, 90.0);
    double x = 0, w = 0, t = 0;
    const double dt = 1e-6;
    const auto f = [](double v) { return accel_limit(v); };
    while (2 * x < d && w < 90.0) {
      const double k1 = f(w), k2 = f(w + 0.5 * dt * k1), k3 = f(w + 0.5 * dt * k2),
                   k4 = f(w + dt * k3);
      double step = dt;
      const double w_next = w + dt * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0;
      if (w_next > 90.0) step = dt * (90.0 - w) / (w_next - w);  // land on w_max
      x += step * (w + step * (k1 + k2 + k3) / 6.0);
      w = std::min(90.0, w_next);
      t += step;
    }
    const double brute = 2 * t + std::max(0.0, (d - 2 * x) / w);
    EXPECT_NEAR(m.duration_s(), brute, 1e-5 * brute) << "D = " << d;
    std::cout << "D = " << d << " rad: " << m.duration_s() << " s (RK4 " << brute << " s)\n";
    // Any constant acceleration within the curve up to the peak speed is slower.
    const double a_min = accel_limit(m.peak_speed_rad_s());
    const auto trap = quell::profiles::MoveProfile::trapezoidal(d, 90.0, a_min);
    EXPECT_LT(m.duration_s(), trap.duration_s()) << "D = " << d;
  }
}

TEST(TorqueSpeed, ShapedMoveLeavesNoVibration) {
  const double f = 2.0, dt = 1e-4;
  const TorqueLimitedMove m(60.0, kCurve, kInertia, 90.0);
  const quell::shaping::ImpulseSequence zv({{0.0, 0.5}, {0.25, 0.5}});  // undamped ZV at 2 Hz
  const quell::Signal raw = m.sample(dt);
  const quell::Signal shaped = quell::profiles::shaped_samples(m, zv, dt);
  const auto run = [&](const quell::Signal& s, double t_end) {
    return quell_test::simulated_residual([&](std::size_t k) { return s.values[k]; }, s.size() - 1,
                                          t_end, 60.0, accel_limit(0), f, 0.0, dt);
  };
  const double before = run(raw, m.duration_s());
  const double after = run(shaped, m.duration_s() + 0.25);
  std::cout << "residual at 2 Hz: unshaped " << before << ", ZV-shaped " << after << '\n';
  EXPECT_GT(before, 0.05);
  EXPECT_LT(after, 1e-4 * before);
}

TEST(TorqueSpeed, RejectsBadCurves) {
  const auto make = [](TorqueSpeedCurve c, double w_max = 50.0) {
    return TorqueLimitedMove(1.0, c, kInertia, w_max);
  };
  try {
    make({{0.0, 20.0, 50.0}, {0.5, 0.6, 0.2}});
    FAIL() << "a rising torque was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("torque_n_m[1] = 0.6"), std::string::npos) << e.what();
  }
  try {
    make({{0.0, 20.0, 50.0}, {0.5, 0.4, -0.1}});
    FAIL() << "a negative torque was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("torque_n_m[2] = -0.1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(make({{0.0, 20.0, 20.0}, {0.5, 0.4, 0.3}}), std::invalid_argument);
  EXPECT_THROW(make({{1.0, 20.0, 60.0}, {0.5, 0.4, 0.3}}), std::invalid_argument);
  EXPECT_THROW(make({{0.0, 20.0}, {0.5, 0.4}}), std::invalid_argument);  // w_max 50 > 20
  EXPECT_THROW(make({{0.0}, {0.5}}), std::invalid_argument);
  EXPECT_THROW(TorqueLimitedMove(-1.0, kCurve, kInertia, 50.0), std::invalid_argument);
  EXPECT_THROW(TorqueLimitedMove(1.0, kCurve, 0.0, 50.0), std::invalid_argument);
}

}  // namespace
