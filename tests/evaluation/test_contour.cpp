// evaluation::contour_errors / contour_error / summarize.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "quell/core/units.hpp"
#include "quell/evaluation/contour.hpp"
#include "quell/geometry/shapes.hpp"
#include "quell/planner/timing.hpp"
#include "quell_test/message.hpp"
#include "quell_test/seeded.hpp"

namespace quell::evaluation {
namespace {

using geometry::Path;
using geometry::Point;
using quell_test::uniform;

constexpr std::uint32_t kSeed = 20240920;
constexpr int kCases = 30;

Trajectory sampled(const Path& path, double speed, double rate, double hold) {
  planner::TimingOptions o;
  o.law = planner::ConstantSpeed{speed};
  return planner::sample(planner::time_path(path, o), rate, hold);
}

// Points p(k) for k = 0 .. n - 1 as a 2-axis trajectory on the grid t0 + k dt.
template <class F>
Trajectory from_points(std::size_t n, double t0, double dt, F&& p) {
  Trajectory tr{t0, dt, {std::vector<double>(n), std::vector<double>(n)}};
  for (std::size_t k = 0; k < n; ++k) {
    const Point q = p(k);
    tr.axes[0][k] = q.x();
    tr.axes[1][k] = q.y();
  }
  return tr;
}

// ---------------------------------------------------------------- contour errors

// A path of more than kIndexedSegments segments goes through a PathIndex: the errors equal
// the segment-by-segment ones (contour_errors_into, Path::distance) bit for bit, for a noisy
// response along a 600-segment path of lines and arcs, also with a prebuilt index.
TEST(ContourErrors, LongPathsAreIndexedWithIdenticalErrors) {
  std::mt19937 rng(kSeed + 77);
  geometry::PathBuilder b({0.0, 0.0});
  for (int k = 0; k < 300; ++k) {
    const double a = 0.3 * std::sin(0.05 * k);
    const double side = k % 2 == 0 ? 1.0 : -1.0;
    const Point along(std::cos(a), std::sin(a)), normal(-side * std::sin(a), side * std::cos(a));
    b.line_to(b.current() + 0.002 * along);
    const Point centre = b.current() + 0.003 * normal;
    b.arc(centre, 0.4 * side);
  }
  const Path path = b.build();
  ASSERT_GT(path.segments().size(), kIndexedSegments);
  const std::size_t n = 3000;
  const Trajectory response = from_points(n, 0.0, 1e-3, [&](std::size_t k) {
    const Point on =
        path.point_at(path.length_m() * static_cast<double>(k) / static_cast<double>(n));
    const Point noise(uniform(rng, -2e-4, 2e-4), uniform(rng, -2e-4, 2e-4));
    return Point(on + noise);
  });
  std::vector<double> direct;
  contour_errors_into(response, path, {}, direct);
  const std::vector<double> indexed = contour_errors(response, path);
  const std::vector<double> prebuilt = contour_errors(response, geometry::PathIndex(path));
  ASSERT_EQ(indexed.size(), n);
  double largest = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    ASSERT_EQ(indexed[k], direct[k]) << "sample " << k;
    ASSERT_EQ(prebuilt[k], direct[k]) << "sample " << k;
    largest = std::max(largest, direct[k]);
  }
  EXPECT_GT(largest, 1e-5);  // the noise is seen
  EXPECT_EQ(contour_error(response, path).max_m, largest);
}

TEST(ContourErrors, ResponseOnThePathButLaggingHasNoContourError) {
  // Contour error is distance to the nearest path point, not time-synchronised tracking error:
  // the path traced at 0.6x the speed lags far behind yet lies on the path.
  for (const Path& path : {geometry::circle(0.7, 0.4), geometry::square(1.2, -0.3),
                           geometry::raster(1.0, 0.5, 0.1, 0.2)}) {
    const Trajectory desired = sampled(path, 0.5, 200.0, 0.0);
    const Trajectory lagging = sampled(path, 0.3, 200.0, 0.0);
    const std::vector<double> e = contour_errors(lagging, path);
    ASSERT_EQ(e.size(), lagging.size());
    for (std::size_t k = 0; k < e.size(); ++k) ASSERT_LT(e[k], 1e-9) << "sample " << k;
    // ... while the tracking error at one instant is large.
    const std::size_t k = desired.size() / 2;
    const double tracking = std::hypot(desired.axes[0][k] - lagging.axes[0][k],
                                       desired.axes[1][k] - lagging.axes[1][k]);
    EXPECT_GT(tracking, 0.1);
    const ContourStats s = contour_error(lagging, path);
    EXPECT_LT(s.max_m, 1e-9);
    EXPECT_EQ(s.samples, lagging.size());
  }
}

TEST(ContourErrors, ConcentricCircleHasConstantErrorD) {
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE(quell_test::trace("Concentric", kSeed, c));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(c));
    const double r = uniform(rng, 0.1, 2.0);
    const double d = uniform(rng, 1e-4, 0.5) * r * (c % 2 == 0 ? 1.0 : -1.0);  // outside / inside
    const Point centre(uniform(rng, -2, 2), uniform(rng, -2, 2));
    const Path path = geometry::circle(
        r, uniform(rng, -kPi, kPi),
        c % 3 == 0 ? geometry::Direction::kClockwise : geometry::Direction::kCounterClockwise,
        centre);
    const double phase = uniform(rng, -kPi, kPi);
    const Trajectory resp = from_points(997, 0.0, 1e-3, [&](std::size_t k) {
      const double a = phase + 5.3 * kTwoPi * static_cast<double>(k) / 997.0;
      return Point(centre + (r + d) * Point(std::cos(a), std::sin(a)));
    });
    const double expect = std::abs(d);
    for (double e : contour_errors(resp, path)) ASSERT_NEAR(e, expect, 1e-12 * (1 + r));
    const ContourStats s = contour_error(resp, path);
    EXPECT_NEAR(s.max_m, expect, 1e-12 * (1 + r));
    EXPECT_NEAR(s.mean_m, expect, 1e-12 * (1 + r));
    EXPECT_NEAR(s.rms_m, expect, 1e-12 * (1 + r));
    EXPECT_NEAR(s.p99_m, expect, 1e-12 * (1 + r));
    EXPECT_EQ(s.samples, 997u);
  }
}

TEST(ContourErrors, OutwardOffsetOfASquareHasErrorD) {
  // The outward offset of a square by d (straight sides pushed out, corners rounded with
  // radius d) is everywhere d from the square.
  const double side = 1.0, d = 0.03;
  const Path sq = geometry::square(side, 0.0);  // corners (0,0) (1,0) (1,1) (0,1)
  std::vector<Point> pts;
  for (int i = 0; i <= 100; ++i) {
    const double u = side * i / 100.0;
    pts.emplace_back(u, -d);
    pts.emplace_back(side + d, u);
    pts.emplace_back(u, side + d);
    pts.emplace_back(-d, u);
  }
  const Point corners[4] = {{0, 0}, {side, 0}, {side, side}, {0, side}};
  for (int c = 0; c < 4; ++c)
    for (int i = 0; i <= 20; ++i) {
      const double a = kPi + c * kPi / 2 + (kPi / 2) * i / 20.0;  // outward quarter at corner c
      pts.push_back(corners[c] + d * Point(std::cos(a), std::sin(a)));
    }
  const Trajectory resp = from_points(pts.size(), 0.0, 0.01, [&](std::size_t k) { return pts[k]; });
  const ContourStats s = contour_error(resp, sq);
  EXPECT_NEAR(s.max_m, d, 1e-12);
  EXPECT_NEAR(s.mean_m, d, 1e-12);
  EXPECT_NEAR(s.rms_m, d, 1e-12);
  EXPECT_NEAR(s.p99_m, d, 1e-12);
}

TEST(ContourErrors, UsesTheFirstTwoAxesOnly) {
  const Path c = geometry::circle(1.0, 0.0);
  Trajectory resp = from_points(50, 0.0, 0.1, [](std::size_t k) {
    const double a = 0.1 * static_cast<double>(k);
    return Point(1.2 * std::cos(a), 1.2 * std::sin(a));
  });
  resp.axes.push_back(std::vector<double>(50, 123.0));  // a z axis far away
  for (double e : contour_errors(resp, c)) ASSERT_NEAR(e, 0.2, 1e-12);
}

TEST(ContourErrors, WindowSelectsSamplesByTimeInclusive) {
  // Sample k at t = 2 + 0.25 k (exact in binary) is at distance 0.01 k from the unit circle.
  const Path c = geometry::circle(1.0, 0.0);
  const Trajectory resp = from_points(
      40, 2.0, 0.25, [](std::size_t k) { return Point(1.0 + 0.01 * static_cast<double>(k), 0.0); });
  const std::vector<double> all = contour_errors(resp, c);
  ASSERT_EQ(all.size(), 40u);
  // [3, 4.5] holds k = 4 .. 10, both ends included.
  const std::vector<double> w = contour_errors(resp, c, Window{3.0, 4.5});
  ASSERT_EQ(w.size(), 7u);
  for (std::size_t i = 0; i < w.size(); ++i)
    EXPECT_NEAR(w[i], 0.01 * static_cast<double>(4 + i), 1e-14);
  // Half-open windows.
  EXPECT_EQ(contour_errors(resp, c, Window{11.0, std::numeric_limits<double>::infinity()}).size(),
            4u);  // k = 36 .. 39
  EXPECT_EQ(contour_errors(resp, c, Window{-std::numeric_limits<double>::infinity(), 2.0}).size(),
            1u);
  const ContourStats s = contour_error(resp, c, Window{3.0, 4.5});
  EXPECT_NEAR(s.max_m, 0.10, 1e-14);
  EXPECT_NEAR(s.mean_m, 0.07, 1e-14);
  EXPECT_EQ(s.samples, 7u);
}

TEST(ContourErrors, RejectsBadInputWithMessages) {
  const Path c = geometry::circle(1.0, 0.0);
  const Trajectory ok{0.0, 0.1, {{1.0, 1.0, 1.0}, {0.0, 0.1, 0.2}}};
  EXPECT_INVALID(contour_errors(ok, c, Window{5.0, 6.0}),
                 "evaluation::contour_errors: no response sample lies inside the window");
  EXPECT_INVALID(contour_errors(ok, c, Window{0.15, 0.12}),
                 "evaluation::contour_errors: no response sample lies inside the window");
  EXPECT_INVALID(contour_error(ok, c, Window{5.0, 6.0}),
                 "evaluation::contour_errors: no response sample lies inside the window");
  const Trajectory one_axis{0.0, 0.1, {{1.0, 1.0}}};
  EXPECT_INVALID(contour_errors(one_axis, c),
                 "evaluation::contour_errors: response has 1 axes; contour error needs x and y");
  Trajectory nan = ok;
  nan.axes[1][2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_INVALID(contour_errors(nan, c),
                 "evaluation::contour_errors: response.axes[1][2] = nan must be finite");
  Trajectory bad_dt = ok;
  bad_dt.dt_s = 0.0;
  EXPECT_INVALID(contour_error(bad_dt, c),
                 "evaluation::contour_errors: response.dt_s = 0 s must be finite and > 0");
  const Trajectory empty{0.0, 0.1, {{}, {}}};
  EXPECT_INVALID(contour_errors(empty, c),
                 "evaluation::contour_errors: response has no samples; it needs at least 1");
}

// ---------------------------------------------------------------- summarize

TEST(Summarize, GoldenSmallVectors) {
  // Hand computation.
  ContourStats s = summarize({3.0, 4.0});
  EXPECT_EQ(s.max_m, 4.0);
  EXPECT_DOUBLE_EQ(s.mean_m, 3.5);
  EXPECT_DOUBLE_EQ(s.rms_m, std::sqrt(12.5));
  EXPECT_EQ(s.p99_m, 4.0);  // nearest rank ceil(0.99 * 2) = 2
  EXPECT_EQ(s.samples, 2u);

  s = summarize({0.5, 0.1, 0.4, 0.2, 0.3});
  EXPECT_EQ(s.max_m, 0.5);
  EXPECT_NEAR(s.mean_m, 0.3, 1e-16);
  EXPECT_NEAR(s.rms_m, std::sqrt(0.11), 1e-16);  // (0.25 + 0.01 + 0.16 + 0.04 + 0.09) / 5
  EXPECT_EQ(s.p99_m, 0.5);                       // rank ceil(4.95) = 5

  s = summarize({0.7});
  EXPECT_EQ(s.max_m, 0.7);
  EXPECT_EQ(s.mean_m, 0.7);
  EXPECT_EQ(s.rms_m, 0.7);
  EXPECT_EQ(s.p99_m, 0.7);
}

TEST(Summarize, P99NearestRankGolden) {
  // Nearest rank: the ceil(0.99 n)-th smallest value. For 1..n (shuffled) that is the value
  // ceil(0.99 n) itself: n = 100 -> 99, 250 -> 248, 1000 -> 990, 50 -> 50.
  std::mt19937 rng(kSeed);
  for (const auto& [n, p99] : std::vector<std::pair<int, double>>{
           {100, 99.0}, {250, 248.0}, {1000, 990.0}, {50, 50.0}, {101, 100.0}, {200, 198.0}}) {
    SCOPED_TRACE("n = " + std::to_string(n));
    std::vector<double> v(static_cast<std::size_t>(n));
    std::iota(v.begin(), v.end(), 1.0);
    std::shuffle(v.begin(), v.end(), rng);
    const ContourStats s = summarize(v);
    EXPECT_EQ(s.p99_m, p99);
    EXPECT_EQ(s.max_m, static_cast<double>(n));
    EXPECT_DOUBLE_EQ(s.mean_m, (n + 1) / 2.0);
    // RMS of 1..n: sqrt((n + 1)(2n + 1) / 6).
    EXPECT_NEAR(s.rms_m, std::sqrt((n + 1.0) * (2.0 * n + 1.0) / 6.0), 1e-12 * n);
  }
  // P99 ignores one outlier in 200 (rank 198), the maximum does not.
  std::vector<double> v(199, 0.001);
  v.push_back(1.0);
  std::shuffle(v.begin(), v.end(), rng);
  const ContourStats s = summarize(v);
  EXPECT_EQ(s.p99_m, 0.001);
  EXPECT_EQ(s.max_m, 1.0);
}

TEST(Summarize, RejectsEmpty) {
  EXPECT_INVALID(summarize({}), "evaluation::summarize: errors is empty");
}

}  // namespace
}  // namespace quell::evaluation
