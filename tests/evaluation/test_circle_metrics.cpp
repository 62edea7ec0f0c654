// evaluation::circle_metrics: radius envelope about the nominal centre and ISO 230-4 circular
// deviation G about the least-squares centre.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "quell/core/units.hpp"
#include "quell/evaluation/contour.hpp"
#include "quell_test/geometry.hpp"
#include "quell_test/message.hpp"
#include "quell_test/seeded.hpp"

namespace quell::evaluation {
namespace {

using geometry::Point;
using quell_test::uniform;
using quell_test::unit;

constexpr std::uint32_t kSeed = 20240921;
constexpr int kCases = 20;

Trajectory from_points(const std::vector<Point>& pts, double t0 = 0.0, double dt = 0.01) {
  Trajectory tr{t0, dt, {std::vector<double>(pts.size()), std::vector<double>(pts.size())}};
  for (std::size_t k = 0; k < pts.size(); ++k) {
    tr.axes[0][k] = pts[k].x();
    tr.axes[1][k] = pts[k].y();
  }
  return tr;
}

// An ellipse with semi-axes a (along angle psi) and b about `centre`, n points at parameter
// 2 pi k / n from phase 0 (n a multiple of 4 puts points exactly on both axes' ends), each
// pushed radially by noise(k).
template <class Noise>
std::vector<Point> ellipse(const Point& centre, double a, double b, double psi, int n,
                           Noise noise) {
  std::vector<Point> pts;
  const Point u = unit(psi), v = unit(psi + kPi / 2);
  for (int k = 0; k < n; ++k) {
    const double th = kTwoPi * k / n;
    const Point d = a * std::cos(th) * u + b * std::sin(th) * v;
    pts.push_back(centre + d + noise(k) * d.normalized());
  }
  return pts;
}

auto no_noise = [](int) { return 0.0; };

TEST(CircleMetrics, PerfectCircle) {
  const Point c(0.3, -0.2);
  const CircleStats s =
      circle_metrics(from_points(ellipse(c, 0.8, 0.8, 0.0, 360, no_noise)), c, 0.8);
  EXPECT_EQ(s.nominal_radius_m, 0.8);
  EXPECT_NEAR(s.r_min_m, 0.8, 1e-14);
  EXPECT_NEAR(s.r_max_m, 0.8, 1e-14);
  EXPECT_NEAR(s.radius_envelope_m, 0.0, 1e-14);
  EXPECT_NEAR(s.max_radius_deviation_m, 0.0, 1e-14);
  EXPECT_NEAR(s.lsq_center_x_m, 0.3, 1e-12);
  EXPECT_NEAR(s.lsq_center_y_m, -0.2, 1e-12);
  EXPECT_NEAR(s.lsq_radius_m, 0.8, 1e-12);
  EXPECT_NEAR(s.circular_deviation_m, 0.0, 1e-12);
}

TEST(CircleMetrics, OffCentreCircleHasEnvelope2eButNoCircularDeviation) {
  // A circle of radius R about nominal + e (cos beta, sin beta), sampled so that the points
  // nearest and farthest from the nominal centre are included: distances from the nominal
  // centre run from R - e to R + e (envelope 2e, max deviation e); about the least-squares
  // centre, which is the true centre, every distance is R (G = 0).
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE(quell_test::trace("OffCentre", kSeed, c));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(c));
    const Point nominal(uniform(rng, -1, 1), uniform(rng, -1, 1));
    const double r = uniform(rng, 0.2, 2.0);
    const double e = uniform(rng, 0.001, 0.1) * r;
    const double beta = uniform(rng, -kPi, kPi);
    const Point centre = nominal + e * unit(beta);
    // Parameter phase beta: point 0 is the farthest, point n/2 the nearest.
    const std::vector<Point> pts = ellipse(centre, r, r, beta, 360, no_noise);
    const CircleStats s = circle_metrics(from_points(pts), nominal, r);
    EXPECT_NEAR(s.r_min_m, r - e, 1e-12);
    EXPECT_NEAR(s.r_max_m, r + e, 1e-12);
    EXPECT_NEAR(s.radius_envelope_m, 2 * e, 1e-12);
    EXPECT_NEAR(s.max_radius_deviation_m, e, 1e-12);
    EXPECT_NEAR(s.lsq_center_x_m, centre.x(), 1e-12);
    EXPECT_NEAR(s.lsq_center_y_m, centre.y(), 1e-12);
    EXPECT_NEAR(s.lsq_radius_m, r, 1e-12);
    EXPECT_NEAR(s.circular_deviation_m, 0.0, 1e-12);
  }
}

TEST(CircleMetrics, OffCentreCircleWithSeededNoise) {
  // Radial noise uniform in [-eta, eta]: G is at most 2 eta plus twice the centre error and,
  // with 720 samples, at least eta. Centre error: the fit's standard error per coordinate is
  // sigma sqrt(2 / N) = (eta / sqrt 3) sqrt(2 / 720) = 0.03 eta, so 0.15 eta is 5 sigma; the
  // radius' is sigma / sqrt N = 0.02 eta, so 0.1 eta is 5 sigma.
  constexpr double eta = 1e-4;
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE(quell_test::trace("OffCentreNoise", kSeed, c));
    std::mt19937 rng(kSeed + 100 + static_cast<std::uint32_t>(c));
    const Point nominal(uniform(rng, -1, 1), uniform(rng, -1, 1));
    const double r = uniform(rng, 0.5, 2.0);
    const double e = uniform(rng, 0.01, 0.05);
    const Point centre = nominal + e * unit(uniform(rng, -kPi, kPi));
    std::uniform_real_distribution<double> noise(-eta, eta);
    const std::vector<Point> pts = ellipse(centre, r, r, 0.0, 720, [&](int) { return noise(rng); });
    const CircleStats s = circle_metrics(from_points(pts), nominal, r);
    EXPECT_NEAR(s.lsq_center_x_m, centre.x(), 0.15 * eta);
    EXPECT_NEAR(s.lsq_center_y_m, centre.y(), 0.15 * eta);
    EXPECT_NEAR(s.lsq_radius_m, r, 0.1 * eta);
    EXPECT_GE(s.circular_deviation_m, eta);
    EXPECT_LE(s.circular_deviation_m, 2.3 * eta);
    EXPECT_NEAR(s.radius_envelope_m, 2 * e, 2 * eta + 1e-6);
  }
}

TEST(CircleMetrics, EllipseCircularDeviationIsAMinusB) {
  // By symmetry the least-squares centre of an ellipse is its centre; the distances from it
  // run from b (minor axis ends) to a (major axis ends), so G = a - b exactly when those
  // points are sampled. With the centre fixed, the geometric fit's radius is the mean
  // distance, which differs from the algebraic (Kasa) fit's sqrt(mean distance^2).
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE(quell_test::trace("Ellipse", kSeed, c));
    std::mt19937 rng(kSeed + 200 + static_cast<std::uint32_t>(c));
    const Point centre(uniform(rng, -1, 1), uniform(rng, -1, 1));
    const double b = uniform(rng, 0.3, 2.0);
    const double a = b * uniform(rng, 1.01, 1.25);
    const double psi = uniform(rng, -kPi, kPi);
    const std::vector<Point> pts = ellipse(centre, a, b, psi, 400, no_noise);
    double mean = 0.0, mean2 = 0.0;
    for (const Point& p : pts) {
      mean += (p - centre).norm() / 400.0;
      mean2 += (p - centre).squaredNorm() / 400.0;
    }
    const double nominal_r = 0.5 * (a + b) * uniform(rng, 0.9, 1.1);
    const CircleStats s = circle_metrics(from_points(pts), centre, nominal_r);
    EXPECT_NEAR(s.lsq_center_x_m, centre.x(), 1e-9);
    EXPECT_NEAR(s.lsq_center_y_m, centre.y(), 1e-9);
    EXPECT_NEAR(s.circular_deviation_m, a - b, 1e-9);
    EXPECT_NEAR(s.radius_envelope_m, a - b, 1e-12);
    EXPECT_NEAR(s.r_min_m, b, 1e-12);
    EXPECT_NEAR(s.r_max_m, a, 1e-12);
    EXPECT_NEAR(s.max_radius_deviation_m,
                std::max(std::abs(a - nominal_r), std::abs(b - nominal_r)), 1e-12);
    EXPECT_NEAR(s.lsq_radius_m, mean, 1e-9);
    EXPECT_GT(std::sqrt(mean2) - mean, 1e-5);  // the fit is geometric, not just algebraic
  }
}

TEST(CircleMetrics, EllipseWithSeededNoise) {
  constexpr double eta = 1e-4;
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE(quell_test::trace("EllipseNoise", kSeed, c));
    std::mt19937 rng(kSeed + 300 + static_cast<std::uint32_t>(c));
    const Point centre(uniform(rng, -1, 1), uniform(rng, -1, 1));
    const double b = uniform(rng, 0.5, 2.0);
    const double a = b * uniform(rng, 1.01, 1.1);
    std::uniform_real_distribution<double> noise(-eta, eta);
    const std::vector<Point> pts =
        ellipse(centre, a, b, uniform(rng, -kPi, kPi), 720, [&](int) { return noise(rng); });
    const CircleStats s = circle_metrics(from_points(pts), centre, b);
    EXPECT_NEAR(s.lsq_center_x_m, centre.x(), 0.15 * eta);
    EXPECT_NEAR(s.lsq_center_y_m, centre.y(), 0.15 * eta);
    // Extremes move by at most eta each, the centre by at most 0.15 eta (see above).
    EXPECT_GE(s.circular_deviation_m, a - b - 2 * eta);
    EXPECT_LE(s.circular_deviation_m, a - b + 2.3 * eta);
  }
}

TEST(CircleMetrics, WindowScoresOnlyTheSamplesInside) {
  // Half a circle inside the window, garbage outside: same metrics as the half circle alone.
  std::vector<Point> half;
  for (int k = 0; k <= 100; ++k) half.push_back(Point(0.1, 0.2) + 1.3 * unit(kPi * k / 100.0));
  std::vector<Point> with_garbage(50, Point(40.0, -7.0));
  with_garbage.insert(with_garbage.end(), half.begin(), half.end());
  with_garbage.insert(with_garbage.end(), 30, Point(-9.0, 3.0));
  // Sample k at t = 1 + 0.5 k: the half circle is k = 50 .. 150, t = 26 .. 76.
  const CircleStats w =
      circle_metrics(from_points(with_garbage, 1.0, 0.5), Point(0, 0), 1.3, Window{26.0, 76.0});
  const CircleStats h = circle_metrics(from_points(half), Point(0, 0), 1.3);
  EXPECT_DOUBLE_EQ(w.r_min_m, h.r_min_m);
  EXPECT_DOUBLE_EQ(w.r_max_m, h.r_max_m);
  EXPECT_DOUBLE_EQ(w.lsq_center_x_m, h.lsq_center_x_m);
  EXPECT_DOUBLE_EQ(w.lsq_radius_m, h.lsq_radius_m);
  EXPECT_DOUBLE_EQ(w.circular_deviation_m, h.circular_deviation_m);
  // The arc determines its circle: centre (0.1, 0.2), radius 1.3.
  EXPECT_NEAR(h.lsq_center_x_m, 0.1, 1e-12);
  EXPECT_NEAR(h.lsq_center_y_m, 0.2, 1e-12);
  EXPECT_NEAR(h.lsq_radius_m, 1.3, 1e-12);
  EXPECT_NEAR(h.circular_deviation_m, 0.0, 1e-12);
}

TEST(CircleMetrics, RejectsBadInputWithMessages) {
  const Trajectory tr = from_points(ellipse(Point(0, 0), 1, 1, 0, 8, no_noise));  // t = 0 .. 0.07
  EXPECT_INVALID(circle_metrics(tr, Point(0, 0), 1.0, Window{0.0, 0.015}),
                 "evaluation::circle_metrics: fewer than 3 response samples inside the window");
  EXPECT_INVALID(circle_metrics(tr, Point(0, 0), 0.0),
                 "evaluation::circle_metrics: nominal_radius_m = 0 m must be finite and > 0");
  EXPECT_INVALID(circle_metrics(tr, Point(0, 0), -1.0),
                 "evaluation::circle_metrics: nominal_radius_m = -1 m must be finite and > 0");
  EXPECT_INVALID(circle_metrics(tr, Point(std::numeric_limits<double>::quiet_NaN(), 0), 1.0),
                 "evaluation::circle_metrics: nominal_center.x = nan m must be finite");
  EXPECT_INVALID(circle_metrics(tr, Point(0, std::numeric_limits<double>::infinity()), 1.0),
                 "evaluation::circle_metrics: nominal_center.y = inf m must be finite");
  const Trajectory one_axis{0.0, 0.1, {{1.0, 1.0, 1.0}}};
  EXPECT_INVALID(circle_metrics(one_axis, Point(0, 0), 1.0),
                 "evaluation::circle_metrics: response has 1 axes; contour error needs x and y");
  Trajectory inf = tr;
  inf.axes[0][3] = std::numeric_limits<double>::infinity();
  EXPECT_INVALID(circle_metrics(inf, Point(0, 0), 1.0),
                 "evaluation::circle_metrics: response.axes[0][3] = inf must be finite");
  EXPECT_NO_THROW((void)circle_metrics(tr, Point(0, 0), 1.0, Window{0.0, 0.02}));  // 3 samples
}

}  // namespace
}  // namespace quell::evaluation
