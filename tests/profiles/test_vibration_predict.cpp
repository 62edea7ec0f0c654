// Residual vibration of profiles predicted from their impulse decomposition
// (profiles/vibration.hpp): the decomposition against the report's two-impulse shapers
// (Eqs. 5-6, 17-19), the prediction against closed forms and against a simulated mode, and the
// sensitivity curves of FIGS. 70, 71 and 74.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "quell/core/signal.hpp"
#include "quell/profiles/vibration.hpp"
#include "quell/shaping/apply.hpp"
#include "simulated_residual.hpp"

namespace {

using quell::profiles::MoveProfile;
using quell::profiles::ProfileKind;
using quell::shaping::Impulse;

constexpr double kPi = std::numbers::pi;

/// Product of two-impulse factors (1 at 0, -1 at t) times `scale`, as time -> amplitude.
std::map<double, double> product(const std::vector<double>& spacings, double scale) {
  std::vector<Impulse> seq{{0.0, scale}};
  for (double t : spacings) {
    std::vector<Impulse> next;
    for (const Impulse& i : seq) {
      next.push_back({i.time_s, i.amplitude});
      next.push_back({i.time_s + t, -i.amplitude});
    }
    seq = next;
  }
  return [&] {
    std::map<double, double> m;
    for (const Impulse& i : seq) {
      // Merge times equal to rounding (t1 + t2 against t3).
      auto it = std::find_if(m.begin(), m.end(),
                             [&](const auto& kv) { return std::abs(kv.first - i.time_s) < 1e-12; });
      if (it == m.end()) {
        m[i.time_s] = i.amplitude;
      } else {
        it->second += i.amplitude;
      }
    }
    std::erase_if(m, [scale](const auto& kv) { return std::abs(kv.second) < 1e-12 * scale; });
    return m;
  }();
}

void expect_same_steps(const std::vector<Impulse>& got, const std::map<double, double>& want) {
  ASSERT_EQ(got.size(), want.size());
  std::size_t i = 0;
  for (const auto& [t, amp] : want) {
    EXPECT_NEAR(got[i].time_s, t, 1e-12) << "step " << i;
    EXPECT_NEAR(got[i].amplitude, amp, 1e-12 * std::abs(amp)) << "step " << i;
    ++i;
  }
}

// Report Eqs. 5-6: the trapezoid's acceleration is a unit step convolved with
// [0, t1; sqrt(a), -sqrt(a)] and [0, t2; sqrt(a), -sqrt(a)].
TEST(Decompose, TrapezoidIsStepTimesTwoTwoImpulseShapers) {
  const auto p = MoveProfile::trapezoidal(3.0, 2.0, 2.0);  // t1 = 1, t2 = 1.5
  const auto d = quell::profiles::decompose(p);
  EXPECT_TRUE(d.jerk_steps.empty());
  const double sa = std::sqrt(2.0);
  expect_same_steps(d.acceleration_steps, product({1.0, 1.5}, sa * sa));
  // Triangle (t1 = t2): the middle steps merge into -2a.
  const auto tri = quell::profiles::decompose(MoveProfile::trapezoidal(2.0, 5.0, 2.0));
  expect_same_steps(tri.acceleration_steps, product({1.0, 1.0}, 2.0));
}

// Report Eqs. 17-19: the S-curve's jerk is a jerk step convolved with three shapers
// [0, t_i; cbrt(j), -cbrt(j)], i = 0, 1, 2.
TEST(Decompose, SCurveIsJerkStepTimesThreeTwoImpulseShapers) {
  const auto p = MoveProfile::s_curve(6.0, 2.0, 2.0, 4.0);  // t0 = 0.5, t1 = 1, t2 = 3
  const auto d = quell::profiles::decompose(p);
  EXPECT_TRUE(d.acceleration_steps.empty());
  const double cj = std::cbrt(4.0);
  expect_same_steps(d.jerk_steps, product({0.5, 1.0, 3.0}, cj * cj * cj));
}

// Parabolic: acceleration steps a (1 + z^t5) and jerk steps -j (1 - z^p2)(z^t1 + z^t3): the two
// added sequences of the report ("two four-impulse shapers that are added").
TEST(Decompose, ParabolicIsTwoAddedSequences) {
  const auto p = MoveProfile::parabolic(7.0, 2.0, 2.0, 4.0);
  const auto e = p.event_times();
  const double t1 = e[0].time_s, t3 = e[2].time_s, t5 = e[4].time_s, p2 = 0.5;
  const auto d = quell::profiles::decompose(p);
  expect_same_steps(d.acceleration_steps, {{0.0, 2.0}, {t5, 2.0}});
  expect_same_steps(d.jerk_steps, {{t1, -4.0}, {t1 + p2, 4.0}, {t3, -4.0}, {t3 + p2, 4.0}});
}

// Undamped closed forms: trapezoid 4 |sin(pi f t1) sin(pi f t2)|; S-curve
// j / (w a) * 8 |sin(pi f t0) sin(pi f t1) sin(pi f t2)|.
TEST(Predict, MatchesUndampedClosedForms) {
  const auto trap = MoveProfile::trapezoidal(5.0, 2.0, 1.3);  // full: v^2/a = 3.08 < 5
  const double t1 = 2.0 / 1.3, t2 = 2.5;
  for (double f : {0.3, 0.77, 1.0, 2.4}) {
    EXPECT_NEAR(quell::profiles::residual_vibration(trap, f, 0.0),
                4 * std::abs(std::sin(kPi * f * t1) * std::sin(kPi * f * t2)), 1e-12);
  }
  const auto s = MoveProfile::s_curve(7.0, 2.0, 2.0, 4.0);  // t0 = 0.5, t1 = 1, t2 = 3.5
  for (double f : {0.3, 0.77, 1.1, 2.4}) {
    const double w = 2 * kPi * f;
    EXPECT_NEAR(quell::profiles::residual_vibration(s, f, 0.0),
                4.0 / (w * 2.0) * 8 *
                    std::abs(std::sin(kPi * f * 0.5) * std::sin(kPi * f) * std::sin(kPi * f * 3.5)),
                1e-12);
  }
}

// The prediction against a simulated spring-only mode on seeded random moves of all three kinds,
// damped and undamped. Simulation step 2e-5 s: the sampling error (w dt)^2/12 is < 1e-8 here.
TEST(Predict, AgreesWithSimulationOnRandomMoves) {
  constexpr std::uint32_t kSeed = 5150;
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0.0;
  for (int i = 0; i < 12; ++i) {
    const double d = 0.05 + 3 * u(rng), v = 0.3 + 2 * u(rng), a = 0.8 + 5 * u(rng),
                 j = 3 + 40 * u(rng), f = 0.3 + 1.7 * u(rng);
    const double zeta = i % 3 == 0 ? 0.0 : (i % 3 == 1 ? 0.03 : 0.15);
    for (auto kind : {ProfileKind::kTrapezoidal, ProfileKind::kSCurve, ProfileKind::kParabolic}) {
      std::ostringstream os;
      os.precision(17);
      os << "seed " << kSeed << " case " << i << " " << quell::profiles::to_string(kind)
         << " D=" << d << " v=" << v << " a=" << a << " j=" << j << " f=" << f << " zeta=" << zeta;
      SCOPED_TRACE(os.str());
      const auto p = MoveProfile::make(kind, d, {v, a, j});
      const double predicted = quell::profiles::residual_vibration(p, f, zeta);
      const double simulated = quell_test::simulated_residual(p, f, zeta, 2e-5);
      EXPECT_NEAR(simulated, predicted, 1e-6 * std::max(predicted, 1e-2));
      worst = std::max(worst, std::abs(simulated - predicted) / std::max(predicted, 1e-2));
    }
  }
  std::cout << "largest |simulated - predicted| / max(predicted, 0.01): " << worst << '\n';
}

// Report FIG. 70: v_max = 2, f = 1 with a_max = 2 (m1 = 1) and a_max = 1 (m1 = 2), "m2 = 3" in
// both; both cancel at f, and doubling m1 doubles the slope of the curve there (less
// insensitivity). Finding: with the printed x_f = 3 the a_max = 1 move cannot reach v_max
// (v^2/a = 4 > 3): it is a triangle with m1 = m2 = sqrt(3), and m2 = 1.5 for a_max = 2 (DIGEST
// section 3). x_f = 6 gives exactly the printed metrics (m1 = 1 or 2, m2 = 3), so it is used.
TEST(Sensitivity, Fig70DoublingM1NarrowsTheNotch) {
  const auto printed = MoveProfile::trapezoidal(3.0, 2.0, 1.0);
  EXPECT_EQ(printed.move_case(), quell::profiles::MoveCase::kVelocityReduced);
  EXPECT_NEAR(*printed.metrics(1.0).m1, std::sqrt(3.0), 1e-12);
  const auto m1_1 = MoveProfile::trapezoidal(6.0, 2.0, 2.0);
  const auto m1_2 = MoveProfile::trapezoidal(6.0, 2.0, 1.0);
  EXPECT_NEAR(*m1_1.metrics(1.0).m1, 1.0, 1e-12);
  EXPECT_NEAR(*m1_2.metrics(1.0).m1, 2.0, 1e-12);
  EXPECT_NEAR(*m1_2.metrics(1.0).m2, 3.0, 1e-12);
  EXPECT_NEAR(*m1_1.metrics(1.0).m2, 3.0, 1e-12);
  const auto c1 = quell::profiles::sensitivity_curve(m1_1, 0.0, 0.5, 1.5, 101);
  const auto c2 = quell::profiles::sensitivity_curve(m1_2, 0.0, 0.5, 1.5, 101);
  ASSERT_EQ(c1.size(), 101u);
  EXPECT_NEAR(c1[50].frequency_hz, 1.0, 1e-12);
  EXPECT_LT(c1[50].residual, 1e-12);
  EXPECT_LT(c2[50].residual, 1e-12);
  // 1% off: |sin(pi f n)| ~ pi n |f - 1|, the m2 factor is common: ratio -> 2.
  EXPECT_NEAR(c2[51].residual / c1[51].residual, 2.0, 0.01);
  // Over the whole +-20% band the m1 = 2 curve is above the m1 = 1 curve.
  for (std::size_t k = 30; k <= 70; ++k) {
    if (k != 50) {
      EXPECT_GT(c2[k].residual, c1[k].residual) << "f = " << c1[k].frequency_hz;
    }
  }
}

// Report FIG. 71: m1 = 1 held, m2 raised from 3 to 6 (a = 2, v = 2, f = 1): both metrics integer,
// a double zero; the longer move's curve rises twice as fast near f.
TEST(Sensitivity, Fig71LongerMoveLosesInsensitivity) {
  const auto m2_3 = MoveProfile::trapezoidal(6.0, 2.0, 2.0);
  const auto m2_6 = MoveProfile::trapezoidal(12.0, 2.0, 2.0);
  EXPECT_NEAR(*m2_3.metrics(1.0).m2, 3.0, 1e-12);
  EXPECT_NEAR(*m2_6.metrics(1.0).m2, 6.0, 1e-12);
  const double r3 = quell::profiles::residual_vibration(m2_3, 1.01, 0.0);
  const double r6 = quell::profiles::residual_vibration(m2_6, 1.01, 0.0);
  EXPECT_NEAR(r6 / r3, 2.0, 0.02);
  // Closed form of the double zero: 4 |sin(pi f) sin(pi f m2)|.
  EXPECT_NEAR(r3, 4 * std::abs(std::sin(kPi * 1.01) * std::sin(3 * kPi * 1.01)), 1e-12);
}

// Report FIG. 74: S-curves (m0, m1, m2) = (0.5, 1, 3) (two integers) and (0.5, 1, 3.5) (one).
// Case 1 is "significantly more insensitive": its 5% band around f is wider.
TEST(Sensitivity, Fig74TwoIntegerMetricsWidenTheBand) {
  const auto two = MoveProfile::s_curve(6.0, 2.0, 2.0, 4.0);
  const auto one = MoveProfile::s_curve(7.0, 2.0, 2.0, 4.0);
  const auto band = [](const MoveProfile& p) {
    const auto c = quell::profiles::sensitivity_curve(p, 0.0, 0.5, 1.5, 2001);
    std::size_t lo = 1000, hi = 1000;
    while (lo > 0 && c[lo - 1].residual <= 0.05) --lo;
    while (hi + 1 < c.size() && c[hi + 1].residual <= 0.05) ++hi;
    return c[hi].frequency_hz - c[lo].frequency_hz;
  };
  const double w_two = band(two), w_one = band(one);
  std::cout << "FIG. 74 5% bands: two integer metrics " << w_two << ", one " << w_one << '\n';
  EXPECT_GT(w_two, 1.5 * w_one);
}

TEST(Predict, RejectsBadModes) {
  const auto p = MoveProfile::trapezoidal(1.0, 1.0, 1.0);
  EXPECT_THROW(quell::profiles::residual_vibration(p, 0.0, 0.0), std::invalid_argument);
  EXPECT_THROW(quell::profiles::residual_vibration(p, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(quell::profiles::sensitivity_curve(p, 0.0, 2.0, 1.0, 10), std::invalid_argument);
  try {
    quell::profiles::residual_vibration(p, std::nan(""), 0.0);
    FAIL() << "NaN frequency accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("frequency_hz"), std::string::npos) << e.what();
  }
}

}  // namespace

namespace {

// Report procedure 7: a profile combined with a shaper for the mode's frequency and damping. The
// damped mode keeps a residual after a tuned trapezoid alone; a ZV for (f, zeta) removes it. The
// prediction is checked against simulating the move shaped offline by shaping::apply.
TEST(PredictShaped, ProcedureSevenCancelsADampedMode) {
  const double f = 1.0, zeta = 0.1;
  const auto p = MoveProfile::trapezoidal(6.0, 2.0, 2.0);  // m1 = 1, m2 = 3: tuned, undamped
  const double alone = quell::profiles::residual_vibration(p, f, zeta);
  EXPECT_GT(alone, 1e-3);  // |1 - e^{zeta w t}| > 0: the damped mode is not cancelled
  const quell::shaping::ImpulseSequence identity;
  EXPECT_NEAR(quell::profiles::residual_vibration(p, identity, f, zeta), alone, 1e-15);
  // A ZV for (f, zeta): 1/(1+K) at 0 and K/(1+K) at T_d/2, K = exp(-zeta pi / sqrt(1 - zeta^2)).
  const double k = std::exp(-zeta * kPi / std::sqrt(1 - zeta * zeta));
  const double td = 1.0 / (f * std::sqrt(1 - zeta * zeta));
  const quell::shaping::ImpulseSequence zv({{0.0, 1 / (1 + k)}, {td / 2, k / (1 + k)}});
  EXPECT_LT(quell::profiles::residual_vibration(p, zv, f, zeta), 1e-12);
  // Off the design frequency the shaped move's prediction equals the simulated shaped move.
  const double f_off = 1.3, dt = 2e-5;
  const auto n = static_cast<std::size_t>(std::ceil(p.duration_s() / dt)) + 1;
  quell::Signal cmd{0.0, dt, std::vector<double>(n)};
  for (std::size_t i = 0; i < n; ++i) cmd.values[i] = p.at(static_cast<double>(i) * dt).position_m;
  const quell::Signal shaped = quell::shaping::apply(zv, cmd);
  const double simulated =
      quell_test::simulated_residual([&](std::size_t i) { return shaped.values[i]; },
                                     shaped.size() - 1, p.duration_s() + zv.last_time_s(),
                                     p.distance_m(), p.peak_acceleration_m_s2(), f_off, zeta, dt);
  const double predicted = quell::profiles::residual_vibration(p, zv, f_off, zeta);
  EXPECT_GT(predicted, 0.05);
  EXPECT_NEAR(simulated, predicted, 1e-6 * predicted);
}

}  // namespace
