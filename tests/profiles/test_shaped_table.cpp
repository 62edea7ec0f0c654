// The integer table-driven shaped trapezoid (profiles/shaped_table.hpp) against the same move in
// floating point: the unshaped discrete trapezoid (acceleration a for A steps, -a from step B,
// velocity and position running sums) shaped offline by shaping::apply.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "quell/core/signal.hpp"
#include "quell/profiles/shaped_table.hpp"
#include "quell/shaping/apply.hpp"

namespace {

using quell::profiles::ShapedTrapezoidTable;
using quell::shaping::Impulse;
using quell::shaping::ImpulseSequence;

/// The floating-point shaped move, one value per step (index k = position after step k).
std::vector<double> reference(double a, int a_steps, int b_steps, const ImpulseSequence& shaper,
                              std::size_t steps) {
  quell::Signal pos{0.0, 1.0, std::vector<double>(steps + 1, 0.0)};  // sample 0: before step 0
  double vel = 0.0, x = 0.0;
  for (std::size_t k = 0; k < steps; ++k) {
    const int i = static_cast<int>(k);
    const double acc = (i < a_steps ? a : 0.0) - (i >= b_steps && i < a_steps + b_steps ? a : 0.0);
    vel += acc;
    x += vel;
    pos.values[k + 1] = x;
  }
  const quell::Signal shaped = quell::shaping::apply(shaper, pos);
  return {shaped.values.begin() + 1, shaped.values.begin() + 1 + static_cast<long>(steps)};
}

/// A random digital shaper: ZV-like positive pairs, or random (possibly negative) taps of unity
/// gain, on integer steps.
ImpulseSequence random_shaper(std::mt19937& rng) {
  std::uniform_int_distribution<int> count(1, 7), gap(1, 60);
  std::uniform_real_distribution<double> u(-0.3, 1.0);
  std::vector<Impulse> imps;
  int t = 0;
  double sum = 0.0;
  const int n = count(rng);
  for (int k = 0; k < n; ++k) {
    const double amp = k == 0 ? 1.0 : u(rng);
    imps.push_back({static_cast<double>(t), amp});
    sum += amp;
    t += gap(rng);
  }
  for (auto& i : imps) i.amplitude /= sum;
  return ImpulseSequence(imps);
}

TEST(ShapedTable, MatchesFloatingPointWithinOneCountOnRandomMoves) {
  constexpr std::uint32_t kSeed = 628;
  std::mt19937 rng(kSeed);
  const auto log_uniform = [&rng](double lo, double hi) {
    std::uniform_real_distribution<double> u(std::log(lo), std::log(hi));
    return std::exp(u(rng));
  };
  int triangles = 0, stops = 0;
  std::int64_t worst = 0;
  for (int c = 0; c < 300; ++c) {
    const auto d = static_cast<std::int64_t>(log_uniform(1, 2e6)) * (c % 5 == 0 ? -1 : 1);
    const double v = log_uniform(1, 3000), a = log_uniform(0.05, 300);
    ImpulseSequence shaper = random_shaper(rng);
    double abs_sum = 0;
    for (const auto& i : shaper.impulses()) abs_sum += std::abs(i.amplitude);
    if (abs_sum >= 4) shaper = ImpulseSequence();  // outside the documented range
    std::ostringstream os;
    os << "seed " << kSeed << " case " << c << ": D = " << d << " counts, v_max = " << v
       << ", a_max = " << a << ", " << shaper.size() << " impulses";
    SCOPED_TRACE(os.str());
    const std::int64_t x0 = 1000;
    ShapedTrapezoidTable table(x0, d, v, a, shaper);
    // Every third move is stopped in an emergency at a random step before its end.
    const bool stop = c % 3 == 1;
    const int stop_at = stop ? std::uniform_int_distribution<int>(
                                   0, table.acceleration_steps() + table.deceleration_start())(rng)
                             : -1;
    if (table.acceleration_steps() == table.deceleration_start()) ++triangles;
    std::vector<std::int64_t> got;
    const int steps = table.total_steps() + 5;
    for (int k = 0; k < steps; ++k) {
      if (k == stop_at) table.stop();
      got.push_back(table.step());
    }
    if (stop) ++stops;
    const auto want = reference(table.acceleration(), table.acceleration_steps(),
                                table.deceleration_start(), shaper, got.size());
    for (std::size_t k = 0; k < got.size(); ++k) {
      const std::int64_t diff = got[k] - (x0 + std::llround(want[k]));
      worst = std::max(worst, std::abs(diff));
      ASSERT_LE(std::abs(diff), 1) << "step " << k << ": " << got[k] << " vs " << x0 + want[k];
    }
    // The move ends exactly where it says: D, or a A' B' after a stop.
    EXPECT_EQ(got.back(), table.end_counts());
    if (!stop) {
      EXPECT_EQ(got.back(), x0 + d);
    }
    EXPECT_TRUE(table.done());
  }
  std::cout << "largest difference " << worst << " count; " << triangles << " short moves, "
            << stops << " emergency stops\n";
  EXPECT_GT(triangles, 10);
}

// The listing's short-move case: A > B gives the triangle A = B = ceil(sqrt(D / a_max)).
TEST(ShapedTable, ShortMoveIsATriangle) {
  const ImpulseSequence zv({{0.0, 0.5}, {10.0, 0.5}});
  ShapedTrapezoidTable t(0, 400, 100.0, 4.0, zv);  // A = 25 > B = 4: sqrt(100) = 10
  EXPECT_EQ(t.acceleration_steps(), 10);
  EXPECT_EQ(t.deceleration_start(), 10);
  EXPECT_DOUBLE_EQ(t.acceleration(), 4.0);
  EXPECT_EQ(t.total_steps(), 30);
  std::int64_t last = 0;
  for (int k = 0; k < 30; ++k) last = t.step();
  EXPECT_EQ(last, 400);
  EXPECT_EQ(t.table_jerk_q30()[0] + t.table_jerk_q30()[1], std::int64_t{4} << 30);
}

// Emergency stop in the slew: the axis decelerates at once (shaped) and rests short of D, beyond
// the position at the stop, at x0 + a A B'.
TEST(ShapedTable, EmergencyStopDeceleratesAtOnce) {
  const ImpulseSequence zv({{0.0, 0.5}, {8.0, 0.5}});
  ShapedTrapezoidTable t(0, 100000, 100.0, 10.0, zv);  // A = 10, B = 1000
  std::int64_t at_stop = 0;
  for (int k = 0; k < 300; ++k) at_stop = t.step();
  t.stop();
  EXPECT_EQ(t.deceleration_start(), 300);
  EXPECT_EQ(t.total_steps(), 318);
  std::int64_t last = 0;
  while (!t.done()) last = t.step();
  EXPECT_EQ(last, t.end_counts());
  EXPECT_EQ(last, std::llround(t.acceleration() * 10 * 300));
  EXPECT_GT(last, at_stop);
  EXPECT_LT(last, 100000);
}

TEST(ShapedTable, RejectsOutOfRangeInput) {
  const ImpulseSequence id;
  EXPECT_THROW(ShapedTrapezoidTable(0, 0, 1.0, 1.0, id), std::invalid_argument);
  EXPECT_THROW(ShapedTrapezoidTable(0, (std::int64_t{1} << 30) + 1, 1.0, 1.0, id),
               std::invalid_argument);
  EXPECT_THROW(ShapedTrapezoidTable(0, 100, 0.0, 1.0, id), std::invalid_argument);
  EXPECT_THROW(ShapedTrapezoidTable(0, 100, 1.0, std::nan(""), id), std::invalid_argument);
  EXPECT_THROW(ShapedTrapezoidTable(0, 100, 1.0, 1.0, ImpulseSequence({{0.0, 0.5}, {2.5, 0.5}})),
               std::invalid_argument);  // off the step grid
  EXPECT_THROW(ShapedTrapezoidTable(0, 100, 1.0, 1.0, ImpulseSequence({{0.0, 0.5}, {2.0, 0.6}})),
               std::invalid_argument);  // gain 1.1
  try {
    ShapedTrapezoidTable(0, 1 << 30, 1e-3, 1e-3, id);  // A B = 1 * 2^30 / 1e-3 steps
    FAIL() << "an overflowing move was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("2^28"), std::string::npos) << e.what();
  }
}

}  // namespace
