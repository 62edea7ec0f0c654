// Seeded property tests on random paths of lines and arcs. Each case builds its own
// std::mt19937 from kSeed + case, so a failure (SCOPED_TRACE prints both) reruns alone.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "quell/core/units.hpp"
#include "quell/geometry/path.hpp"
#include "quell_test/geometry.hpp"
#include "quell_test/random_path.hpp"
#include "quell_test/seeded.hpp"

namespace quell::geometry {
namespace {

using quell_test::near;
using quell_test::uniform;
using quell_test::unit;

constexpr std::uint32_t kSeed = 20240611;
constexpr int kCases = 40;

// 1..6 segments: lines of length 0.05..1 m in any direction, arcs of radius 0.05..1 m around a
// centre in any direction with any sweep 0.01 <= |sweep| <= 2 pi. May self-intersect.
constexpr quell_test::RandomPathOptions kPaths{.max_segments = 6, .min_sweep_rad = 0.01};

// A simple (non-self-intersecting) path: the heading stays within +-70 degrees of +x, so x
// grows strictly with s. Joints are tangent or kinked at random; arcs turn either way.
Path random_x_monotone_path(std::mt19937& rng) {
  constexpr double kMax = 70.0 * kPi / 180.0;
  PathBuilder b(Point(uniform(rng, -1, 1), uniform(rng, -1, 1)));
  double heading = uniform(rng, -kMax, kMax);
  const int n = std::uniform_int_distribution<int>(1, 8)(rng);
  for (int k = 0; k < n; ++k) {
    if (uniform(rng, 0, 1) < 0.5) heading = uniform(rng, -kMax, kMax);  // a kink
    if (uniform(rng, 0, 1) < 0.5) {
      b.line_to(b.current() + uniform(rng, 0.05, 1.5) * unit(heading));
      continue;
    }
    // Turn left if there is room to, else right; the end heading stays within +-kMax.
    const double sign =
        (kMax - heading > 0.02 && uniform(rng, 0, 1) < 0.5) || heading < -kMax + 0.02 ? 1.0 : -1.0;
    const double room = sign > 0 ? kMax - heading : heading + kMax;
    const double sweep = sign * uniform(rng, 0.01, room);
    const double r = uniform(rng, 0.05, 1.5);
    b.arc(b.current() + r * unit(heading + sign * kPi / 2), sweep);
    heading += sweep;
  }
  return b.build();
}

TEST(PathProperties, ClosestMatchesDenseBruteForceAndNeverExceedsIt) {
  constexpr int kSamples = 20000;
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE(quell_test::trace("random_path", kSeed, c));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(c));
    const Path path = quell_test::random_path(rng, kPaths);
    // Samples spread over the segments in proportion to length, each segment's two ends
    // included: a nearest point at a corner is then sampled exactly (a uniform grid in s
    // would miss it by up to h/2, a first-order error).
    std::vector<Point> samples;
    samples.reserve(kSamples + 2 * path.segments().size());
    for (const Segment& seg : path.segments()) {
      const int m = 1 + static_cast<int>(std::ceil(kSamples * seg.length_m() / path.length_m()));
      for (int k = 0; k < m; ++k)
        samples.push_back(seg.point_at(k == m - 1 ? seg.length_m() : seg.length_m() * k / (m - 1)));
    }
    const double h = path.length_m() / kSamples;  // >= the spacing of every segment's samples
    const BoundingBox box = path.bounding_box();
    for (int q = 0; q < 25; ++q) {
      SCOPED_TRACE(q);
      const Point p(uniform(rng, box.min.x() - 0.5, box.max.x() + 0.5),
                    uniform(rng, box.min.y() - 0.5, box.max.y() + 0.5));
      double brute = std::numeric_limits<double>::infinity();
      for (const Point& s : samples) brute = std::min(brute, (p - s).norm());
      const PathProjection proj = path.closest(p);
      // The exact minimum never exceeds any sample's distance. The nearest sample lies within
      // h/2 of the exact foot (corners are sampled exactly), so brute - exact is about
      // (h/2)^2 (1 + d/r) / (2 d): within 1e-4 relative unless p is within ~100 h of the
      // path, where the sampling bound h^2 / d applies instead (observed <= 0.52 h^2 / d).
      EXPECT_LE(proj.distance_m, brute + 1e-12);
      EXPECT_GE(proj.distance_m, brute - std::max(1e-4 * brute, h * h / std::max(brute, h)));
      EXPECT_NEAR(proj.distance_m, (p - proj.point).norm(), 1e-12);
      EXPECT_TRUE(near(path.point_at(proj.s_m), proj.point, 1e-9));
      const double s0 = path.segment_start_s_m(proj.segment);
      EXPECT_GE(proj.s_m, s0 - 1e-12);
      EXPECT_LE(proj.s_m, s0 + path.segments()[proj.segment].length_m() + 1e-12);
    }
  }
}

TEST(PathProperties, ClosestOfAPointOnThePathRecoversItsArcLength) {
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE(quell_test::trace("random_x_monotone_path", kSeed, c));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(c));
    const Path path = random_x_monotone_path(rng);
    for (int q = 0; q < 50; ++q) {
      const double s = q == 0 ? 0.0 : q == 1 ? path.length_m() : uniform(rng, 0, path.length_m());
      SCOPED_TRACE(s);
      const PathProjection proj = path.closest(path.point_at(s));
      EXPECT_LE(proj.distance_m, 1e-12);
      EXPECT_NEAR(proj.s_m, s, 1e-9);
    }
  }
  // On self-intersecting paths the s may be another pass through the same point.
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE(quell_test::trace("random_path", kSeed, c));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(c));
    const Path path = quell_test::random_path(rng, kPaths);
    for (int q = 0; q < 50; ++q) {
      const Point p = path.point_at(uniform(rng, 0, path.length_m()));
      const PathProjection proj = path.closest(p);
      EXPECT_LE(proj.distance_m, 1e-12);
      EXPECT_TRUE(near(path.point_at(proj.s_m), p, 1e-9));
    }
  }
}

TEST(PathProperties, TangentAndCurvatureAreNumericalDerivatives) {
  constexpr double kH = 1e-5;  // central-difference step, m
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE(quell_test::trace("random_path", kSeed, c));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(c));
    const Path path = quell_test::random_path(rng, kPaths);
    for (int q = 0; q < 50; ++q) {
      // A point at least 2 kH inside one segment, so both stencil points share it.
      const std::size_t i =
          std::uniform_int_distribution<std::size_t>(0, path.segments().size() - 1)(rng);
      const double s0 = path.segment_start_s_m(i);
      const double s = s0 + uniform(rng, 2 * kH, path.segments()[i].length_m() - 2 * kH);
      SCOPED_TRACE(s);
      const Point d = (path.point_at(s + kH) - path.point_at(s - kH)) / (2 * kH);
      EXPECT_NEAR(d.norm(), 1.0, 1e-6);  // parametrised by arc length
      const Point t = path.tangent_at(s);
      EXPECT_NEAR(t.norm(), 1.0, 1e-14);
      EXPECT_TRUE(near(t, d.normalized(), 1e-6));
      const Point dt = (path.tangent_at(s + kH) - path.tangent_at(s - kH)) / (2 * kH);
      const Point normal(-t.y(), t.x());
      EXPECT_NEAR(dt.dot(normal), path.curvature_at(s), 1e-6 * (1 + std::abs(dt.dot(normal))));
    }
  }
}

TEST(PathProperties, SegmentsJoinAndBoundingBoxIsTight) {
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE(quell_test::trace("random_path", kSeed, c));
    std::mt19937 rng(kSeed + static_cast<std::uint32_t>(c));
    const Path path = quell_test::random_path(rng, kPaths);
    const auto& segs = path.segments();
    double sum = 0.0;
    for (std::size_t i = 0; i < segs.size(); ++i) {
      SCOPED_TRACE(i);
      EXPECT_NEAR(path.segment_start_s_m(i), sum, 1e-12);
      EXPECT_TRUE(near(path.point_at(path.segment_start_s_m(i)), segs[i].start(), 1e-12));
      EXPECT_TRUE(near(segs[i].point_at(segs[i].length_m()), segs[i].end(), 0.0));
      if (i > 0) {
        EXPECT_TRUE(near(segs[i].start(), segs[i - 1].end(), kJoinTolerance_m));
      }
      sum += segs[i].length_m();
    }
    EXPECT_NEAR(path.length_m(), sum, 1e-12);
    EXPECT_NO_THROW((void)Path::from_segments(segs));  // the joins pass validation again
    // Every sample lies in the box; the box is reached to within the sample spacing.
    constexpr int kSamples = 20000;
    const double h = path.length_m() / (kSamples - 1);
    const BoundingBox box = path.bounding_box();
    Point lo = Point::Constant(std::numeric_limits<double>::infinity());
    Point hi = -lo;
    for (int k = 0; k < kSamples; ++k) {
      const Point p = path.point_at(std::min(path.length_m(), k * h));
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    EXPECT_TRUE((lo.array() >= box.min.array() - 1e-12).all());
    EXPECT_TRUE((hi.array() <= box.max.array() + 1e-12).all());
    EXPECT_TRUE(near(lo, box.min, h));
    EXPECT_TRUE(near(hi, box.max, h));
  }
}

}  // namespace
}  // namespace quell::geometry
