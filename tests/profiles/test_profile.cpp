// Golden values and rejected input of quell::profiles::MoveProfile.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include "quell/profiles/profile.hpp"
#include "quell_test/message.hpp"

namespace {

using quell::profiles::Limits;
using quell::profiles::MoveCase;
using quell::profiles::MoveProfile;
using quell::profiles::ProfileKind;
using quell_test::message_of;

constexpr double kTol = 1e-12;  // golden values below are exact up to rounding

void expect_state(const MoveProfile& p, double t, double pos, double vel, double acc) {
  SCOPED_TRACE("t = " + std::to_string(t));
  const auto s = p.at(t);
  EXPECT_NEAR(s.position_m, pos, kTol);
  EXPECT_NEAR(s.velocity_m_s, vel, kTol);
  EXPECT_NEAR(s.acceleration_m_s2, acc, kTol);
}

// Source: report Eqs. 1-3 and 7-8 with v_max = 2, a_max = 2, x_f = 3, f = 1 (the FIG. 70
// example). t1 = v/a = 1, t2 = x_f/v = 1.5, t3 = 2.5, m1 = 1, m2 = 1.5. The report prints
// m2 = 3, which contradicts its own Eq. 8 (DIGEST section 3).
TEST(TrapezoidGolden, ReportFig70Example) {
  const auto p = MoveProfile::trapezoidal(3.0, 2.0, 2.0);
  EXPECT_EQ(p.kind(), ProfileKind::kTrapezoidal);
  EXPECT_EQ(p.move_case(), MoveCase::kFull);
  EXPECT_DOUBLE_EQ(p.duration_s(), 2.5);
  ASSERT_EQ(p.event_times().size(), 3u);
  EXPECT_EQ(p.event_times()[0].name, "t1");
  EXPECT_DOUBLE_EQ(p.event_times()[0].time_s, 1.0);
  EXPECT_EQ(p.event_times()[1].name, "t2");
  EXPECT_DOUBLE_EQ(p.event_times()[1].time_s, 1.5);
  EXPECT_DOUBLE_EQ(p.event_times()[2].time_s, 2.5);
  const auto m = p.metrics(1.0);
  EXPECT_DOUBLE_EQ(m.m1.value(), 1.0);
  EXPECT_DOUBLE_EQ(m.m2.value(), 1.5);
  EXPECT_FALSE(m.m0 || m.n1 || m.n2);
  ASSERT_EQ(p.segments().size(), 3u);
  EXPECT_DOUBLE_EQ(p.segments()[1].t_start_s, 1.0);
  EXPECT_DOUBLE_EQ(p.segments()[1].p0_m, 1.0);
  EXPECT_DOUBLE_EQ(p.segments()[1].v0_m_s, 2.0);
  // Hand values: p = a t^2/2 while accelerating; slew at 2 m/s from (1 s, 1 m).
  expect_state(p, 0.5, 0.25, 1.0, 2.0);
  expect_state(p, 1.5, 2.0, 2.0, -2.0);  // right-continuous: deceleration starts at t2
  expect_state(p, 2.0, 2.75, 1.0, -2.0);
  expect_state(p, 2.5, 3.0, 0.0, 0.0);
  expect_state(p, -1.0, 0.0, 0.0, 0.0);
  expect_state(p, 99.0, 3.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(p.peak_velocity_m_s(), 2.0);
  EXPECT_DOUBLE_EQ(p.peak_acceleration_m_s2(), 2.0);
  EXPECT_FALSE(p.jerk_m_s3());
}

// Hand computation: D = 1 < v^2/a = 2, so v_peak = sqrt(a D) = sqrt(2), t1 = t2 = 1/sqrt(2).
TEST(TrapezoidGolden, ShortMoveIsTriangular) {
  const auto p = MoveProfile::trapezoidal(1.0, 2.0, 2.0);
  EXPECT_EQ(p.move_case(), MoveCase::kVelocityReduced);
  EXPECT_NEAR(p.peak_velocity_m_s(), std::sqrt(2.0), kTol);
  EXPECT_NEAR(p.duration_s(), std::sqrt(2.0), kTol);
  EXPECT_EQ(p.segments().size(), 2u);  // the empty slew is not stored
  const auto m = p.metrics(2.0);
  EXPECT_NEAR(*m.m1, std::sqrt(2.0), kTol);  // (1/sqrt 2) * 2 Hz, from the actual peak
  EXPECT_NEAR(*m.m2, std::sqrt(2.0), kTol);
  expect_state(p, std::sqrt(0.5), 0.5, std::sqrt(2.0), -2.0);
}

// Hand computation, v = 2, a = 2, j = 4, D = 6, f = 1 (report FIG. 74 case 1: m0 = 0.5, m1 = 1,
// m2 = 3). t0 = a/j = 0.5, t1 = v/a = 1, t2 = D/v = 3, t3 = 4.5. At t0: p = j t0^3/6 = 1/12,
// v = j t0^2/2 = 0.5. At t1: v = 0.5 + 2*0.5 = 1.5, p = 1/12 + 0.25 + 0.25 = 7/12. At t0 + t1:
// v = 2, p = v (t0 + t1)/2 = 1.5. Slew to t2: p = 4.5. The rest is point-symmetric.
TEST(SCurveGolden, HandComputedFullMove) {
  const auto p = MoveProfile::s_curve(6.0, 2.0, 2.0, 4.0);
  EXPECT_EQ(p.move_case(), MoveCase::kFull);
  EXPECT_DOUBLE_EQ(p.duration_s(), 4.5);
  ASSERT_EQ(p.segments().size(), 7u);
  ASSERT_EQ(p.event_times().size(), 4u);
  EXPECT_EQ(p.event_times()[0].name, "t0");
  EXPECT_DOUBLE_EQ(p.event_times()[0].time_s, 0.5);
  EXPECT_DOUBLE_EQ(p.event_times()[1].time_s, 1.0);
  EXPECT_DOUBLE_EQ(p.event_times()[2].time_s, 3.0);
  EXPECT_DOUBLE_EQ(p.event_times()[3].time_s, 4.5);
  const auto m = p.metrics(1.0);
  EXPECT_DOUBLE_EQ(*m.m0, 0.5);
  EXPECT_DOUBLE_EQ(*m.m1, 1.0);
  EXPECT_DOUBLE_EQ(*m.m2, 3.0);
  EXPECT_FALSE(m.n1 || m.n2);
  expect_state(p, 0.25, 4.0 * 0.015625 / 6.0, 0.125, 1.0);
  expect_state(p, 0.5, 1.0 / 12.0, 0.5, 2.0);
  expect_state(p, 1.0, 7.0 / 12.0, 1.5, 2.0);
  expect_state(p, 1.5, 1.5, 2.0, 0.0);
  expect_state(p, 2.25, 3.0, 2.0, 0.0);
  expect_state(p, 3.5, 6.0 - 7.0 / 12.0, 1.5, -2.0);
  expect_state(p, 4.0, 6.0 - 1.0 / 12.0, 0.5, -2.0);
  EXPECT_DOUBLE_EQ(p.at(1.2).jerk_m_s3, -4.0);
  EXPECT_DOUBLE_EQ(p.at(4.2).jerk_m_s3, 4.0);
}

// Hand computation of the three short-move cases (v_max = 2, a_max = 2, j = 4 unless stated).
TEST(SCurveGolden, ShortMoveCases) {
  // D = 2 < v (a/j + v/a) = 3, D >= 2 a^3/j^2 = 1: v^2 + v a^2/j - a D = v^2 + v - 4 = 0.
  const auto p = MoveProfile::s_curve(2.0, 2.0, 2.0, 4.0);
  const double v = (-1.0 + std::sqrt(17.0)) / 2.0;
  EXPECT_EQ(p.move_case(), MoveCase::kVelocityReduced);
  EXPECT_NEAR(p.peak_velocity_m_s(), v, kTol);
  EXPECT_DOUBLE_EQ(p.peak_acceleration_m_s2(), 2.0);
  EXPECT_NEAR(p.duration_s(), 0.5 + v / 2.0 + 2.0 / v, kTol);
  EXPECT_EQ(p.segments().size(), 6u);  // no slew
  // D = 0.5 < 1: a = (D j^2/2)^(1/3) = 4^(1/3), v = a^2/j, duration 4 a/j.
  const auto q = MoveProfile::s_curve(0.5, 2.0, 2.0, 4.0);
  const double a = std::cbrt(4.0);
  EXPECT_EQ(q.move_case(), MoveCase::kBothReduced);
  EXPECT_NEAR(q.peak_acceleration_m_s2(), a, kTol);
  EXPECT_NEAR(q.peak_velocity_m_s(), a * a / 4.0, kTol);
  EXPECT_NEAR(q.duration_s(), a, kTol);
  EXPECT_EQ(q.segments().size(), 4u);
  EXPECT_NEAR(*q.metrics(1.0).m0, *q.metrics(1.0).m1, kTol);  // t0 = t1
  // v_max = 0.5 < a^2/j = 1: a = sqrt(v j) = sqrt 2; t0 = t1 = sqrt(2)/4; t2 = D/v = 12.
  const auto r = MoveProfile::s_curve(6.0, 0.5, 2.0, 4.0);
  EXPECT_EQ(r.move_case(), MoveCase::kAccelerationReduced);
  EXPECT_NEAR(r.peak_acceleration_m_s2(), std::sqrt(2.0), kTol);
  EXPECT_DOUBLE_EQ(r.peak_velocity_m_s(), 0.5);
  EXPECT_NEAR(r.duration_s(), 12.0 + std::sqrt(2.0) / 2.0, kTol);
  EXPECT_NEAR(r.at(6.0).velocity_m_s, 0.5, kTol);
}

// Hand computation, v = 2, a = 2, j = 4, D = 6, f = 1. p1 = 1, p2 = 0.5, p3 = 3,
// p4 = a^3/(12 v j^2) = 1/48, p3' = p3 + p4. t1 = 0.75, t2 = 1.25, t3 = 2.75 + 1/48,
// t4 = 3.25 + 1/48, t5 = 4 + 1/48. At t1: p = a t1^2/2 = 0.5625, v = 1.5. Over [t1, t2]:
// p += 1.5*0.5 + 2*0.25/2 - 4*0.125/6, so p(t2) = 1.5 - 1/48 and v(t2) = 2. The deceleration
// phase also covers 1.5 - 1/48 (same integration) and the slew 2 (t3 - t2) = 3 + 1/24: D = 6.
TEST(ParabolicGolden, HandComputedFullMove) {
  const auto p = MoveProfile::parabolic(6.0, 2.0, 2.0, 4.0);
  const double p4 = 1.0 / 48.0;
  EXPECT_EQ(p.move_case(), MoveCase::kFull);
  ASSERT_EQ(p.event_times().size(), 5u);
  const double expected[] = {0.75, 1.25, 2.75 + p4, 3.25 + p4, 4.0 + p4};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(p.event_times()[i].name, "t" + std::to_string(i + 1));
    EXPECT_NEAR(p.event_times()[i].time_s, expected[i], kTol);
  }
  EXPECT_NEAR(p.duration_s(), 4.0 + p4, kTol);
  expect_state(p, 0.0, 0.0, 0.0, 2.0);  // acceleration steps up at t = 0
  expect_state(p, 0.75, 0.5625, 1.5, 2.0);
  expect_state(p, 1.0, 0.5625 + 0.375 + 0.0625 - 4.0 / 6.0 / 64.0, 1.875, 1.0);
  expect_state(p, 1.25, 1.5 - p4, 2.0, 0.0);
  expect_state(p, 2.75 + p4, 4.5 + p4, 2.0, 0.0);       // 1.5 - p4 + 2 (1.5 + p4)
  expect_state(p, 4.0, 6.0 - p4 * p4, 2.0 * p4, -2.0);  // a = -2 over the last p4 seconds
  expect_state(p, p.duration_s(), 6.0, 0.0, 0.0);
  const auto m = p.metrics(1.0);
  EXPECT_NEAR(*m.m1, 3.25 + p4, kTol);
  EXPECT_NEAR(*m.m2, 0.75, kTol);
  EXPECT_NEAR(*m.n1, 1.5 + p4, kTol);
  EXPECT_NEAR(*m.n2, 0.5, kTol);
  EXPECT_FALSE(m.m0);
}

// The report's printed times (Eqs. 32-36, p3 = x_f/v without p4) applied to the same
// acceleration shape cover only x_f - v p4. Independent check: integrate that acceleration twice
// with a fine trapezoidal rule (error ~1e-10 here).
TEST(ParabolicGolden, ReportPrintedTimesFallShortByVP4) {
  const double v = 2.0, a = 2.0, j = 4.0, xf = 6.0;
  const double p1 = v / a, p2 = a / j, p3 = xf / v, p4 = a * a * a / (12.0 * v * j * j);
  const double t1 = p1 - p2 / 2, t2 = p1 + p2 / 2, t3 = p3 - p2 / 2, t4 = p3 + p2 / 2, t5 = p3 + p1;
  const auto acc = [&](double t) {
    if (t < t1) return a;
    if (t < t2) return a - j * (t - t1);
    if (t < t3) return 0.0;
    if (t < t4) return -j * (t - t3);
    if (t < t5) return -a;
    return 0.0;
  };
  const int n = 2'000'000;
  const double h = t5 / n;
  double vel = 0.0, pos = 0.0;
  for (int k = 0; k < n; ++k) {
    const double v_next = vel + 0.5 * h * (acc(k * h) + acc((k + 1) * h));
    pos += 0.5 * h * (vel + v_next);
    vel = v_next;
  }
  EXPECT_NEAR(vel, 0.0, 1e-5);
  EXPECT_NEAR(pos, xf - v * p4, 1e-5);
  EXPECT_GT(std::abs(pos - xf), 0.04);  // v p4 = 1/24: the printed times do not reach x_f
  // The corrected profile ends at x_f and is t5 = p3 + p4 + p1 long.
  const auto p = MoveProfile::parabolic(xf, v, a, j);
  EXPECT_NEAR(p.duration_s(), t5 + p4, kTol);
  EXPECT_NEAR(p.at(std::nextafter(p.duration_s(), 0.0)).position_m, xf, kTol);
}

// Hand computation of the parabolic short-move cases (v_max = 2, a_max = 2, j = 4 unless stated).
TEST(ParabolicGolden, ShortMoveCases) {
  // D = 2 < v^2/a + v a/j - a^3/(12 j^2) = 3 - 1/24, D >= (2/3) a^3/j^2 = 1/3:
  // v^2 + v - a (D + a^3/(12 j^2)) = v^2 + v - 49/12 = 0.
  const auto p = MoveProfile::parabolic(2.0, 2.0, 2.0, 4.0);
  const double v = (-1.0 + std::sqrt(1.0 + 49.0 / 3.0)) / 2.0;
  EXPECT_EQ(p.move_case(), MoveCase::kVelocityReduced);
  EXPECT_NEAR(p.peak_velocity_m_s(), v, kTol);
  EXPECT_NEAR(p.event_times()[2].time_s, p.event_times()[1].time_s, kTol);  // t3 = t2
  EXPECT_EQ(p.segments().size(), 4u);
  // D = 0.2 < 1/3: t1 = 0, a = (1.5 D j^2)^(1/3) = 4.8^(1/3), v = a^2/(2 j), duration 2 a/j.
  const auto q = MoveProfile::parabolic(0.2, 2.0, 2.0, 4.0);
  const double a = std::cbrt(4.8);
  EXPECT_EQ(q.move_case(), MoveCase::kBothReduced);
  EXPECT_NEAR(q.peak_acceleration_m_s2(), a, kTol);
  EXPECT_NEAR(q.peak_velocity_m_s(), a * a / 8.0, kTol);
  EXPECT_NEAR(q.duration_s(), a / 2.0, kTol);
  EXPECT_EQ(q.event_times()[0].time_s, 0.0);
  EXPECT_EQ(q.segments().size(), 2u);
  // v_max = 0.25 < a^2/(2 j) = 0.5: a = sqrt(2 v j) = sqrt 2, t1 = 0.
  const auto r = MoveProfile::parabolic(6.0, 0.25, 2.0, 4.0);
  EXPECT_EQ(r.move_case(), MoveCase::kAccelerationReduced);
  EXPECT_NEAR(r.peak_acceleration_m_s2(), std::sqrt(2.0), kTol);
  EXPECT_DOUBLE_EQ(r.peak_velocity_m_s(), 0.25);
  EXPECT_EQ(*r.metrics(1.0).m2, 0.0);
  EXPECT_NEAR(r.at(12.0).velocity_m_s, 0.25, kTol);
}

TEST(MoveProfile, MakeDispatchesOnKind) {
  const Limits lim{2.0, 2.0, 4.0};
  EXPECT_DOUBLE_EQ(MoveProfile::make(ProfileKind::kTrapezoidal, 3.0, lim).duration_s(), 2.5);
  EXPECT_DOUBLE_EQ(MoveProfile::make(ProfileKind::kSCurve, 6.0, lim).duration_s(), 4.5);
  EXPECT_EQ(MoveProfile::make(ProfileKind::kParabolic, 6.0, lim).kind(), ProfileKind::kParabolic);
  EXPECT_FALSE(MoveProfile::make(ProfileKind::kTrapezoidal, 3.0, lim).jerk_m_s3());
  EXPECT_NO_THROW(MoveProfile::make(ProfileKind::kTrapezoidal, 3.0, Limits{2.0, 2.0, {}}));
}

TEST(MoveProfile, KindAndCaseNamesRoundTrip) {
  for (auto k : {ProfileKind::kTrapezoidal, ProfileKind::kSCurve, ProfileKind::kParabolic}) {
    EXPECT_EQ(quell::profiles::parse_profile_kind(quell::profiles::to_string(k)), k);
  }
  EXPECT_EQ(quell::profiles::to_string(ProfileKind::kSCurve), "scurve");
  EXPECT_EQ(quell::profiles::to_string(MoveCase::kBothReduced), "both_reduced");
}

TEST(RejectedInput, MessagesNameFunctionParameterValueUnitAndRule) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(message_of([] { (void)MoveProfile::s_curve(1.0, 1.0, 1.0, -1.0); }),
            "profiles::MoveProfile::s_curve: jerk_m_s3 = -1 m/s^3 must be finite and > 0");
  EXPECT_EQ(message_of([] { (void)MoveProfile::trapezoidal(-1.0, 2.0, 2.0); }),
            "profiles::MoveProfile::trapezoidal: distance_m = -1 m must be finite and > 0");
  EXPECT_EQ(message_of([] { (void)MoveProfile::trapezoidal(0.0, 2.0, 2.0); }),
            "profiles::MoveProfile::trapezoidal: distance_m = 0 m must be finite and > 0");
  EXPECT_EQ(message_of([&] { (void)MoveProfile::parabolic(1.0, nan, 1.0, 1.0); }),
            "profiles::MoveProfile::parabolic: v_max_m_s = nan m/s must be finite and > 0");
  EXPECT_EQ(message_of([&] { (void)MoveProfile::parabolic(1.0, 1.0, inf, 1.0); }),
            "profiles::MoveProfile::parabolic: a_max_m_s2 = inf m/s^2 must be finite and > 0");
  EXPECT_EQ(message_of([] {
              (void)MoveProfile::make(ProfileKind::kSCurve, 1.0, {1.0, 0.0, 1.0});
            }),
            "profiles::MoveProfile::make: limits.a_max_m_s2 = 0 m/s^2 must be finite and > 0");
  EXPECT_EQ(
      message_of([] {
        (void)MoveProfile::make(ProfileKind::kSCurve, 1.0, {1.0, 1.0, {}});
      }),
      "profiles::MoveProfile::make: limits.jerk_m_s3 is missing; a scurve profile requires it");
  EXPECT_EQ(
      message_of([] {
        (void)MoveProfile::make(ProfileKind::kParabolic, 1.0, {1.0, 1.0, {}});
      }),
      "profiles::MoveProfile::make: limits.jerk_m_s3 is missing; a parabolic profile requires it");
  // A jerk that is present is checked even though the trapezoid does not use it.
  EXPECT_THAT(message_of([&] {
                (void)MoveProfile::make(ProfileKind::kTrapezoidal, 1.0, {1.0, 1.0, nan});
              }),
              testing::HasSubstr("limits.jerk_m_s3 = nan m/s^3 must be finite and > 0"));
  const auto p = MoveProfile::trapezoidal(1.0, 1.0, 1.0);
  EXPECT_EQ(message_of([&] { (void)p.metrics(0.0); }),
            "profiles::MoveProfile::metrics: frequency_hz = 0 Hz must be finite and > 0");
  EXPECT_EQ(message_of([&] { (void)p.at(nan); }),
            "profiles::MoveProfile::at: t_s = nan s must not be NaN");
  EXPECT_NO_THROW((void)p.at(inf));
  EXPECT_EQ(message_of([] { (void)quell::profiles::parse_profile_kind("s-curve"); }),
            "profiles::parse_profile_kind: kind = \"s-curve\" must be one of trapezoidal, scurve, "
            "parabolic");
  // Finite limits whose ratios overflow a double are rejected, not returned as inf/nan.
  EXPECT_THAT(message_of([] { (void)MoveProfile::s_curve(1e300, 1e300, 1e-300, 1e-300); }),
              testing::HasSubstr("outside the numerical range"));
}

}  // namespace
