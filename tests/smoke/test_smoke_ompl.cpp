// Smoke test: OMPL 1.5 links and plans a collision-free path, reproducibly and without any
// wall-clock limit.
//
// Problem: the unit square [0, 1]^2 (unit: m) with a disc obstacle of radius 0.2 at its
// centre; from (0.1, 0.1) to (0.9, 0.9), whose straight line passes through the disc centre.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include <ompl/base/PlannerStatus.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

constexpr double kCx = 0.5, kCy = 0.5;   // m, obstacle centre
constexpr double kObstacleRadius = 0.2;  // m, the real obstacle
// The validity checker keeps this much clearance from the obstacle. Together with the motion
// validator's step h (below) it guarantees that a checked segment never enters the real disc:
// two consecutive checked points at least kCheckRadius from the centre and at most h apart
// bound the segment between them to at least sqrt(kCheckRadius^2 - (h/2)^2) from the centre.
constexpr double kClearance = 0.01;  // m
constexpr double kCheckRadius = kObstacleRadius + kClearance;
// Motion validator step. OMPL's default is 1% of the space's extent (sqrt(2) * 1% = 14 mm
// here), longer than the clearance; set it explicitly well below: 2.5 mm.
constexpr double kMotionStep = 0.0025;  // m
constexpr std::uint_fast32_t kSeed = 20261213;

double distance_to_centre(double x, double y) {
  return std::hypot(x - kCx, y - kCy);
}

// Shortest distance from the obstacle centre to the segment (ax, ay)-(bx, by), in closed form.
double segment_distance_to_centre(double ax, double ay, double bx, double by) {
  const double dx = bx - ax, dy = by - ay;
  const double len2 = dx * dx + dy * dy;
  const double t =
      len2 > 0.0 ? std::clamp(((kCx - ax) * dx + (kCy - ay) * dy) / len2, 0.0, 1.0) : 0.0;
  return distance_to_centre(ax + t * dx, ay + t * dy);
}

// Length of the shortest path around a disc of radius r between two points at distance d from
// its centre on opposite sides (angle pi apart): two tangents plus the arc between them.
double shortest_around_disc(double d, double r) {
  const double tangent = std::sqrt(d * d - r * r);
  const double arc_angle = M_PI - 2.0 * std::acos(r / d);
  return 2.0 * tangent + r * arc_angle;
}

const double* xy(const ob::State* s) {
  return s->as<ob::RealVectorStateSpace::StateType>()->values;
}

TEST(SmokeOmpl, RrtConnectFindsAValidPathAroundTheDiscBoundedByIterations) {
  // Seed before OMPL creates any random number generator, or sampling is not reproducible.
  ompl::RNG::setSeed(kSeed);
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  EXPECT_EQ(ompl::RNG::getSeed(), kSeed);

  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0.0);
  bounds.setHigh(1.0);
  space->setBounds(bounds);

  og::SimpleSetup ss(space);
  ss.setStateValidityChecker([&ss](const ob::State* s) {
    const double* p = xy(s);
    return ss.getSpaceInformation()->satisfiesBounds(s) &&
           distance_to_centre(p[0], p[1]) > kCheckRadius;
  });
  // The resolution is a fraction of the space's maximum extent (the diagonal, sqrt(2) m).
  ss.getSpaceInformation()->setStateValidityCheckingResolution(kMotionStep /
                                                               space->getMaximumExtent());
  ss.setPlanner(std::make_shared<og::RRTConnect>(ss.getSpaceInformation()));

  ob::ScopedState<ob::RealVectorStateSpace> start(space), goal(space);
  start[0] = 0.1;
  start[1] = 0.1;
  goal[0] = 0.9;
  goal[1] = 0.9;
  ss.setStartAndGoalStates(start, goal);
  ss.setup();
  EXPECT_NEAR(space->getLongestValidSegmentLength(), kMotionStep, 1e-15);

  // Bounded by the number of times the planner asks "stop now?" (once per RRTConnect
  // iteration, plus a few while taking start and goal states), not by wall time.
  constexpr unsigned int kMaxChecks = 20000;
  ob::IterationTerminationCondition iterations(kMaxChecks);
  const ob::PlannerStatus status = ss.solve(iterations);
  ASSERT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION) << "seed " << kSeed;
  EXPECT_LT(iterations.getTimesCalled(), kMaxChecks);
  EXPECT_GT(iterations.getTimesCalled(), 0u);

  const double raw_length = ss.getSolutionPath().length();
  ob::IterationTerminationCondition simplify_checks(1000);
  ss.simplifySolution(simplify_checks);
  og::PathGeometric& path = ss.getSolutionPath();
  ASSERT_GE(path.getStateCount(), 3u);  // the straight line is blocked: at least one corner

  // Endpoints are exactly the requested start and goal.
  EXPECT_EQ(xy(path.getState(0))[0], 0.1);
  EXPECT_EQ(xy(path.getState(0))[1], 0.1);
  EXPECT_EQ(xy(path.getState(path.getStateCount() - 1))[0], 0.9);
  EXPECT_EQ(xy(path.getState(path.getStateCount() - 1))[1], 0.9);

  // Every vertex valid; every segment, in closed form and finely sampled, outside the real disc.
  const double guaranteed =
      std::sqrt(kCheckRadius * kCheckRadius - 0.25 * kMotionStep * kMotionStep);
  ASSERT_GT(guaranteed, kObstacleRadius);
  std::size_t samples = 0;
  for (std::size_t i = 0; i < path.getStateCount(); ++i) {
    EXPECT_TRUE(ss.getSpaceInformation()->isValid(path.getState(i)))
        << "vertex " << i << " seed " << kSeed;
  }
  for (std::size_t i = 0; i + 1 < path.getStateCount(); ++i) {
    const double* a = xy(path.getState(i));
    const double* b = xy(path.getState(i + 1));
    EXPECT_GE(segment_distance_to_centre(a[0], a[1], b[0], b[1]), guaranteed) << "segment " << i;
    const double length = std::hypot(b[0] - a[0], b[1] - a[1]);
    const auto n = static_cast<std::size_t>(std::ceil(length / 1e-4));  // 0.1 mm spacing
    for (std::size_t k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) / static_cast<double>(n);
      const double x = a[0] + t * (b[0] - a[0]), y = a[1] + t * (b[1] - a[1]);
      ASSERT_GT(distance_to_centre(x, y), kObstacleRadius)
          << "segment " << i << " t " << t << " seed " << kSeed;
      ASSERT_TRUE(x >= 0.0 && x <= 1.0 && y >= 0.0 && y <= 1.0);
      ++samples;
    }
  }
  EXPECT_GT(samples, 10000u);  // the path is > 1.2 m long

  // No path avoiding the disc is shorter than the taut string around it (d = 0.4 sqrt(2)).
  const double d = std::hypot(0.4, 0.4);
  const double lower = shortest_around_disc(d, kObstacleRadius);  // 1.2029 m
  EXPECT_NEAR(lower, 1.20285, 1e-5);
  EXPECT_GE(path.length(), lower);
  EXPECT_LE(path.length(), raw_length + 1e-12);  // simplifying never lengthens
  // After simplification the path is within 10 % of the best one possible with the clearance;
  // the detour via a corner of the square (1.6 m) would fail this.
  EXPECT_LE(path.length(), 1.1 * shortest_around_disc(d, kCheckRadius)) << "seed " << kSeed;

  // For the XML report (--gtest_output=xml): what this seed did.
  RecordProperty("termination_checks", static_cast<int>(iterations.getTimesCalled()));
  RecordProperty("raw_length_m", std::to_string(raw_length));
  RecordProperty("simplified_length_m", std::to_string(path.length()));
  RecordProperty("simplified_states", static_cast<int>(path.getStateCount()));
}

}  // namespace
