// The real-time streaming shaper (shaping/streaming.hpp) against offline convolution
// (shaping/apply.hpp), sample for sample, on seeded random shapers and commands.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "quell/shaping/apply.hpp"
#include "quell/shaping/closed_form.hpp"
#include "quell/shaping/streaming.hpp"

namespace {

using quell::Signal;
using quell::shaping::DigitalTap;
using quell::shaping::Impulse;
using quell::shaping::ImpulseSequence;
using quell::shaping::StreamingShaper;

/// Streams a whole command: reset at its first value (apply() holds it before the record), one
/// step per sample, then the flushed tail.
std::vector<double> stream(StreamingShaper& s, const Signal& u) {
  s.reset(u.values.front());
  std::vector<double> out(u.size() + s.tail_samples());
  for (std::size_t k = 0; k < u.size(); ++k) out[k] = s.step(u.values[k]);
  s.flush(std::span<double>(out).subspan(u.size()));
  return out;
}

TEST(Streaming, EqualsOfflineConvolutionOnRandomShapersAndCommands) {
  constexpr std::uint32_t kSeed = 8675309;
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> count(1, 25), delay(0, 400), len(1, 3000);
  for (int c = 0; c < 200; ++c) {
    SCOPED_TRACE("seed " + std::to_string(kSeed) + " case " + std::to_string(c));
    const double dt = c % 2 == 0 ? 1e-3 : 0.37e-4;  // a round and an awkward sample period
    std::vector<Impulse> imps;
    const int n = count(rng);
    for (int i = 0; i < n; ++i) imps.push_back({delay(rng) * dt, u(rng) + (i == 0 ? 3.0 : 0.0)});
    const ImpulseSequence seq(imps);
    Signal cmd{0.0, dt, std::vector<double>(len(rng))};
    double x = 0.0;
    for (double& v : cmd.values) v = (x += u(rng));
    StreamingShaper s(seq, dt);
    const std::vector<double> got = stream(s, cmd);
    const Signal want = quell::shaping::apply(seq, cmd);
    ASSERT_EQ(got.size(), want.size());
    double scale = 1.0;
    for (double v : cmd.values) scale = std::max(scale, std::abs(v));
    for (std::size_t k = 0; k < got.size(); ++k)
      ASSERT_NEAR(got[k], want.values[k], 1e-12 * scale) << "sample " << k;
    // After the tail the output has settled at gain * last input.
    EXPECT_NEAR(got.back(), seq.gain() * cmd.values.back(), 1e-12 * scale);
    // reset() makes a second pass identical; process() equals step().
    s.reset(cmd.values.front());
    std::vector<double> block(cmd.size());
    s.process(cmd.values, block);
    for (std::size_t k = 0; k < block.size(); ++k) ASSERT_EQ(block[k], got[k]);
  }
}

TEST(Streaming, ZvdOnItsOwnGridMatchesOffline) {
  // A ZVD at 2 Hz undamped has impulses at 0, 0.25, 0.5 s: on a 1 ms grid.
  const ImpulseSequence zvd = quell::shaping::zvd(2.0, 0.0);
  StreamingShaper s(zvd, 1e-3);
  EXPECT_EQ(s.tail_samples(), 500u);
  ASSERT_EQ(s.taps().size(), 3u);
  EXPECT_EQ(s.taps()[1].delay_samples, 250u);
  EXPECT_NEAR(s.gain(), 1.0, 1e-15);
  Signal step{0.0, 1e-3, std::vector<double>(100, 1.0)};
  step.values[0] = 0.0;
  const auto want = quell::shaping::apply(zvd, step);
  const auto got = stream(s, step);
  for (std::size_t k = 0; k < got.size(); ++k) ASSERT_NEAR(got[k], want.values[k], 1e-15);
}

TEST(Streaming, TapsConstructorMergesAndSorts) {
  const std::vector<DigitalTap> taps{{3, 0.25}, {0, 0.5}, {3, 0.25}};
  StreamingShaper s(taps);
  ASSERT_EQ(s.taps().size(), 2u);
  EXPECT_EQ(s.taps()[1].delay_samples, 3u);
  EXPECT_DOUBLE_EQ(s.taps()[1].amplitude, 0.5);
  s.reset(2.0);
  EXPECT_DOUBLE_EQ(s.step(2.0), 2.0);                    // at rest at 2: output gain * 2
  EXPECT_DOUBLE_EQ(s.step(4.0), 0.5 * 4.0 + 0.5 * 2.0);  // sample 1
  std::vector<double> tail(5);
  s.flush(tail);  // samples 2..6, input held at 4
  EXPECT_DOUBLE_EQ(tail[0], 3.0);
  EXPECT_DOUBLE_EQ(tail[1], 3.0);
  EXPECT_DOUBLE_EQ(tail[2], 4.0);  // the delay-3 tap reaches the 4 given at sample 1
  EXPECT_DOUBLE_EQ(tail[4], 4.0);
}

TEST(Streaming, RefusesImpulsesOffTheGrid) {
  const ImpulseSequence zv = quell::shaping::zv(3.0, 0.0);  // second impulse at 1/6 s
  try {
    StreamingShaper s(zv, 1e-3);
    FAIL() << "an impulse at 1/6 s was accepted on a 1 ms grid";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("impulse 1"), std::string::npos) << msg;
    EXPECT_NE(msg.find("not on the sample grid"), std::string::npos) << msg;
    EXPECT_NE(msg.find("dt_s = 0.001"), std::string::npos) << msg;
  }
  // Within 1e-9 s of the grid is on it (binary representation of k dt).
  const ImpulseSequence near_grid({{0.0, 0.5}, {0.1 + 5e-10, 0.5}});
  EXPECT_NO_THROW(StreamingShaper(near_grid, 1e-3));
  const ImpulseSequence off_grid({{0.0, 0.5}, {0.1 + 2e-9, 0.5}});
  EXPECT_THROW(StreamingShaper(off_grid, 1e-3), std::invalid_argument);
  EXPECT_THROW(StreamingShaper(zv, 0.0), std::invalid_argument);
  EXPECT_THROW(StreamingShaper(zv, std::nan("")), std::invalid_argument);
  EXPECT_THROW(StreamingShaper(std::vector<DigitalTap>{}), std::invalid_argument);
  const ImpulseSequence huge({{0.0, 0.5}, {1e9, 0.5}});
  EXPECT_THROW(StreamingShaper(huge, 1.0), std::invalid_argument);
  StreamingShaper ok(std::vector<DigitalTap>{{0, 1.0}});
  std::vector<double> in(3), out(2);
  EXPECT_THROW(ok.process(in, out), std::invalid_argument);
}

}  // namespace
