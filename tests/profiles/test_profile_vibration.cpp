// Cross-check of the report's metrics against physics, independent of any other module.
//
// An undamped mode x'' + w^2 x = w^2 u driven by a rest-to-rest command u(t) rings after the move
// with amplitude |integral a(t) exp(-i w t) dt| / w, a = u'' (integrate by parts twice). The
// integral is computed here by Gauss-Legendre quadrature of MoveProfile::at(t).acceleration and
// reported relative to a / w, the ringing left by one acceleration step of the peak size.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <sstream>

#include "quell/profiles/profile.hpp"

namespace {

using quell::profiles::MoveProfile;
using quell::profiles::ProfileKind;
using Complex = std::complex<double>;

constexpr double kPi = std::numbers::pi;
constexpr double kZero = 1e-9;  // "no vibration": quadrature and rounding are ~1e-13 here
constexpr double kBad = 0.5;    // a clearly excited mode (a single step gives 1)

/// w |integral a(t) exp(-i w t) dt| / a_peak, by 5-point Gauss-Legendre on 200 subintervals per
/// period inside each segment (the segment boundaries only place the nodes; values come from at()).
double residual(const MoveProfile& p, double frequency_hz) {
  static constexpr double kX[] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386641,
                                  0.9061798459386641};
  static constexpr double kW[] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                                  0.2369268850561891, 0.2369268850561891};
  const double w = 2 * kPi * frequency_hz;
  Complex sum = 0.0;
  for (const auto& s : p.segments()) {
    const int n = 1 + static_cast<int>(s.duration_s * frequency_hz * 200);
    const double h = s.duration_s / n;
    for (int k = 0; k < n; ++k) {
      for (int g = 0; g < 5; ++g) {
        const double t = s.t_start_s + (k + 0.5 + 0.5 * kX[g]) * h;
        sum += 0.5 * h * kW[g] * p.at(t).acceleration_m_s2 * std::polar(1.0, -w * t);
      }
    }
  }
  return std::abs(sum) * w / p.peak_acceleration_m_s2();
}

Complex z(double w, double t) {
  return std::polar(1.0, -w * t);
}

/// The same quantity in closed form from the event times (derivation in profile.hpp):
/// trapezoid |(1 - z^t1)(1 - z^t2)|; S-curve j/(w a) |(1 - z^t0)(1 - z^t1)(1 - z^t2)|;
/// parabolic |(1 + z^t5) - j/(i w a) (1 - z^p2)(z^t1 + z^t3)|.
double closed_form(const MoveProfile& p, double frequency_hz) {
  const double w = 2 * kPi * frequency_hz;
  const double a = p.peak_acceleration_m_s2();
  const auto e = p.event_times();
  switch (p.kind()) {
    case ProfileKind::kTrapezoidal:
      return std::abs((1.0 - z(w, e[0].time_s)) * (1.0 - z(w, e[1].time_s)));
    case ProfileKind::kSCurve:
      return *p.jerk_m_s3() / (w * a) *
             std::abs((1.0 - z(w, e[0].time_s)) * (1.0 - z(w, e[1].time_s)) *
                      (1.0 - z(w, e[2].time_s)));
    case ProfileKind::kParabolic: {
      const double j = *p.jerk_m_s3();
      const Complex ramps = j / (Complex(0.0, 1.0) * w * a) * (1.0 - z(w, a / j)) *
                            (z(w, e[0].time_s) + z(w, e[2].time_s));
      return std::abs(1.0 + z(w, e[4].time_s) - ramps);
    }
  }
  return -1.0;
}

/// A parabolic move whose corrected p3' = x_f / v + p4 is given: x_f = v p3' - a^3/(12 j^2).
MoveProfile parabolic_with_p3(double p3, double v, double a, double j) {
  return MoveProfile::parabolic(v * p3 - a * a * a / (12 * j * j), v, a, j);
}

TEST(Vibration, QuadratureMatchesClosedFormOnRandomMoves) {
  constexpr std::uint32_t kSeed = 777;
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 60; ++i) {
    const double d = 0.01 + 5 * u(rng), v = 0.1 + 2 * u(rng), a = 0.5 + 5 * u(rng),
                 j = 2 + 40 * u(rng), f = 0.2 + 3 * u(rng);
    for (auto kind : {ProfileKind::kTrapezoidal, ProfileKind::kSCurve, ProfileKind::kParabolic}) {
      std::ostringstream os;
      os.precision(17);
      os << "seed " << kSeed << " case " << i << " " << quell::profiles::to_string(kind)
         << " D=" << d << " v=" << v << " a=" << a << " j=" << j << " f=" << f;
      SCOPED_TRACE(os.str());
      const auto p = MoveProfile::make(kind, d, {v, a, j});
      EXPECT_NEAR(residual(p, f), closed_form(p, f), 1e-9);
    }
  }
}

// Report Eqs. 9-12: m1 or m2 integer cancels the mode; m = integer + 0.5 (other not integer)
// excites it. f = 1 Hz.
TEST(Vibration, TrapezoidIntegerMetricsCancel) {
  const auto good1 = MoveProfile::trapezoidal(2.0 * 2.65, 2.0, 2.0);  // m1 = 1, m2 = 2.65
  const auto good2 = MoveProfile::trapezoidal(1.3 * 3.0, 1.3, 2.0);   // m1 = 0.65, m2 = 3
  const auto bad1 = MoveProfile::trapezoidal(3.0 * 2.3, 3.0, 2.0);    // m1 = 1.5, m2 = 2.3
  const auto bad2 = MoveProfile::trapezoidal(1.4 * 2.5, 1.4, 2.0);    // m1 = 0.7, m2 = 2.5
  EXPECT_NEAR(*good1.metrics(1.0).m1, 1.0, 1e-12);
  EXPECT_NEAR(*good2.metrics(1.0).m2, 3.0, 1e-12);
  EXPECT_NEAR(*bad1.metrics(1.0).m1, 1.5, 1e-12);
  EXPECT_NEAR(*bad2.metrics(1.0).m2, 2.5, 1e-12);
  const double r_bad1 = residual(bad1, 1.0), r_bad2 = residual(bad2, 1.0);
  EXPECT_GT(r_bad1, kBad);
  EXPECT_GT(r_bad2, kBad);
  EXPECT_NEAR(r_bad1, 4 * std::sin(0.3 * kPi), 1e-9);  // |1 - z^t1| = 2, |1 - z^t2| = 2 sin(.3 pi)
  EXPECT_LT(residual(good1, 1.0), kZero * r_bad1);
  EXPECT_LT(residual(good2, 1.0), kZero * r_bad1);
  // Short (triangular) move: the metrics use the actual peak, sqrt(a D) = 2, so t1 = t2 = 1 s.
  // The requested v_max / a_max = 2.5 s would wrongly predict a bad move.
  const auto tri = MoveProfile::trapezoidal(2.0, 5.0, 2.0);
  EXPECT_NEAR(*tri.metrics(1.0).m1, 1.0, 1e-12);
  EXPECT_LT(residual(tri, 1.0), kZero * r_bad1);
}

// Report Eqs. 23-28: any integer S-curve metric cancels the mode. f = 1 Hz.
TEST(Vibration, SCurveAnyIntegerMetricCancels) {
  const auto good0 = MoveProfile::s_curve(3.4 * 3.3, 3.4, 2.0, 2.0);  // m0 = 1, m1 1.7, m2 3.3
  const auto good1 = MoveProfile::s_curve(4.0 * 3.3, 4.0, 2.0, 5.0);  // m0 .4, m1 = 2, m2 3.3
  const auto good2 = MoveProfile::s_curve(2.6 * 3.0, 2.6, 2.0, 5.0);  // m0 .4, m1 1.3, m2 = 3
  const auto bad0 = MoveProfile::s_curve(2.6 * 3.3, 2.6, 2.0, 4.0);   // m0 = .5, m1 1.3, m2 3.3
  const auto bad2 = MoveProfile::s_curve(2.6 * 3.5, 2.6, 2.0, 5.0);   // m0 .4, m1 1.3, m2 = 3.5
  EXPECT_NEAR(*good0.metrics(1.0).m0, 1.0, 1e-12);
  EXPECT_NEAR(*good1.metrics(1.0).m1, 2.0, 1e-12);
  EXPECT_NEAR(*good2.metrics(1.0).m2, 3.0, 1e-12);
  const double r_bad = residual(bad0, 1.0);
  EXPECT_GT(r_bad, kBad);
  EXPECT_GT(residual(bad2, 1.0), kBad);
  for (const auto* p : {&good0, &good1, &good2}) EXPECT_LT(residual(*p, 1.0), kZero * r_bad);
  // Very short move (a and v reduced, t0 = t1): t0 = a/j = 1 s needs a = 2, j = 2, D = 2a^3/j^2.
  const auto tiny = MoveProfile::s_curve(4.0, 10.0, 50.0, 2.0);
  ASSERT_EQ(tiny.move_case(), quell::profiles::MoveCase::kBothReduced);
  EXPECT_NEAR(*tiny.metrics(1.0).m0, 1.0, 1e-12);
  EXPECT_LT(residual(tiny, 1.0), kZero * r_bad);
}

// Report FIG. 74: (m0, m1, m2) = (0.5, 1, 3) has two integer metrics, (0.5, 1, 3.5) one. Both
// cancel at f; 2% off f the first leaves far less (a double zero: quadratic, not linear).
TEST(Vibration, SCurveTwoIntegerMetricsAreMoreInsensitive) {
  const auto two = MoveProfile::s_curve(6.0, 2.0, 2.0, 4.0);
  const auto one = MoveProfile::s_curve(7.0, 2.0, 2.0, 4.0);
  EXPECT_NEAR(*one.metrics(1.0).m2, 3.5, 1e-12);
  EXPECT_LT(residual(two, 1.0), kZero);
  EXPECT_LT(residual(one, 1.0), kZero);
  const double r_two = residual(two, 1.02), r_one = residual(one, 1.02);
  EXPECT_LT(r_two, 0.25 * r_one);
  EXPECT_NEAR(r_two, closed_form(two, 1.02), 1e-9);
}

// Parabolic profile. The exact rule (profile.hpp, Metrics): m1 + m2 = t5 f = integer + 0.5 and
// (n1 or n2 integer). f = 1 Hz throughout.
TEST(Vibration, ParabolicCorrectedRuleCancels) {
  // The brief's case m1, n2 integer, with m2 = 0.5: a = j = 2 (p2 = 1), v = 2 (t1 = 0.5),
  // p3' = 4.5 (t4 = 5, t5 = 5.5).
  const auto mn = parabolic_with_p3(4.5, 2.0, 2.0, 2.0);
  const auto m = mn.metrics(1.0);
  EXPECT_NEAR(*m.m1, 5.0, 1e-12);
  EXPECT_NEAR(*m.m2, 0.5, 1e-12);
  EXPECT_NEAR(*m.n2, 1.0, 1e-12);
  // n2 integer, t5 = 5.5, neither m1 = 4.7 nor m2 = 0.8 an integer: a = j = 2, v = 2.6.
  const auto n2_only = parabolic_with_p3(4.2, 2.6, 2.0, 2.0);
  EXPECT_NEAR(*n2_only.metrics(1.0).m1 + *n2_only.metrics(1.0).m2, 5.5, 1e-12);
  // n1 integer (t3 - t1 = 2.5), t5 = 5.5: a = 2, j = 5 (p2 = 0.4), v = 3 (p1 = 1.5), p3' = 4.
  const auto n1_only = parabolic_with_p3(4.0, 3.0, 2.0, 5.0);
  EXPECT_NEAR(*n1_only.metrics(1.0).n1, 2.0, 1e-12);
  EXPECT_NEAR(*n1_only.metrics(1.0).m2, 1.3, 1e-12);
  // Report's bad rule 1 (Eq. 43): m1 = 4.5, m2 = 0.5 (t5 = 5): a = 2, j = 4, v = 1.5, p3' = 4.25.
  const auto bad = parabolic_with_p3(4.25, 1.5, 2.0, 4.0);
  EXPECT_NEAR(*bad.metrics(1.0).m1, 4.5, 1e-12);
  EXPECT_NEAR(*bad.metrics(1.0).m2, 0.5, 1e-12);
  const double r_bad = residual(bad, 1.0);
  EXPECT_NEAR(r_bad, 2.0, 1e-9);  // n1 = 3 removes the ramps' part; |1 + z^t5| = 2
  EXPECT_LT(residual(mn, 1.0), kZero * r_bad);
  EXPECT_LT(residual(n2_only, 1.0), kZero * r_bad);
  EXPECT_LT(residual(n1_only, 1.0), kZero * r_bad);
  // Report's bad rule 2: n1 = 3.5, n2 = 0.5 (a = 2, j = 4, v = 2.6, p3' = 5.3).
  const auto bad_n = parabolic_with_p3(5.3, 2.6, 2.0, 4.0);
  EXPECT_NEAR(*bad_n.metrics(1.0).n1, 3.5, 1e-12);
  EXPECT_GT(residual(bad_n, 1.0), kBad);
}

// Finding: the report's "good" rule (Eqs. 41-42) alone does not cancel the mode. m1 = 5 and
// n2 = 1 integers but m2 = 0.8 (t5 = 5.8) leaves 2 |cos(pi m2)| = 1.618 step-equivalents, as much
// as a bad move; likewise m2 = 1 and n1 integer with m1 = 4.2.
TEST(Vibration, ParabolicReportRuleAloneIsNotSufficient) {
  const auto p = parabolic_with_p3(4.5, 2.6, 2.0, 2.0);  // a = j = 2, v = 2.6: t1 = 0.8, t4 = 5
  const auto m = p.metrics(1.0);
  EXPECT_NEAR(*m.m1, 5.0, 1e-12);
  EXPECT_NEAR(*m.n2, 1.0, 1e-12);
  EXPECT_NEAR(*m.m2, 0.8, 1e-12);
  EXPECT_NEAR(residual(p, 1.0), 2 * std::cos(0.2 * kPi), 1e-9);
  EXPECT_GT(residual(p, 1.0), kBad);
  // m2 = t1 = 1 and n1 = p3' - p1 - 0.5 = 2: a = 2, j = 5 (p2 = 0.4), v = 2.4 (p1 = 1.2),
  // p3' = 3.7; then m1 = t4 = 3.9 and the residual is 2 |cos(pi m1)| = 1.90.
  const auto q = parabolic_with_p3(3.7, 2.4, 2.0, 5.0);
  const auto mq = q.metrics(1.0);
  EXPECT_NEAR(*mq.m2, 1.0, 1e-12);
  EXPECT_NEAR(*mq.n1, 2.0, 1e-12);
  EXPECT_NEAR(residual(q, 1.0), 2 * std::abs(std::cos(kPi * *mq.m1)), 1e-9);
  EXPECT_GT(residual(q, 1.0), kBad);
}

}  // namespace
