#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "quell/shaping/impulse_sequence.hpp"

using quell::shaping::convolve;
using quell::shaping::Impulse;
using quell::shaping::ImpulseSequence;
using ::testing::HasSubstr;

TEST(ImpulseSequence, SortsAndMergesEqualTimes) {
  ImpulseSequence s({{0.5, 0.25}, {0.0, 0.5}, {0.5, 0.25}});
  ASSERT_EQ(s.size(), 2u);
  EXPECT_DOUBLE_EQ(s[0].time_s, 0.0);
  EXPECT_DOUBLE_EQ(s[1].time_s, 0.5);
  EXPECT_DOUBLE_EQ(s[1].amplitude, 0.5);
  EXPECT_DOUBLE_EQ(s.gain(), 1.0);
  EXPECT_DOUBLE_EQ(s.duration_s(), 0.5);
  EXPECT_DOUBLE_EQ(s.centroid_s(), 0.25);
}

TEST(ImpulseSequence, ConvolutionOfTwoZvIsZvdUndamped) {
  ImpulseSequence zv({{0.0, 0.5}, {0.5, 0.5}});
  ImpulseSequence zvd = convolve(zv, zv);
  ASSERT_EQ(zvd.size(), 3u);  // the two impulses at 0.5 s are merged
  EXPECT_DOUBLE_EQ(zvd[0].amplitude, 0.25);
  EXPECT_DOUBLE_EQ(zvd[1].amplitude, 0.5);
  EXPECT_DOUBLE_EQ(zvd[2].amplitude, 0.25);
  EXPECT_DOUBLE_EQ(zvd[2].time_s, 1.0);
}

TEST(ImpulseSequence, CancellingImpulsesAreDroppedButZeroGainIsRejected) {
  ImpulseSequence s({{0.0, 1.0}, {0.3, 0.5}, {0.3, -0.5}});
  EXPECT_EQ(s.size(), 1u);
  try {
    ImpulseSequence bad({{0.0, 1.0}, {0.2, -1.0}});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("total gain (sum of amplitudes) = 0 must be non-zero"));
  }
}

TEST(ImpulseSequence, RejectsNegativeTimesAndNaN) {
  try {
    ImpulseSequence bad({{0.0, 1.0}, {-0.1, 1.0}});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "shaping::ImpulseSequence: impulses[1].time_s = -0.1 s must be finite and >= 0");
  }
  EXPECT_THROW(ImpulseSequence({{0.0, std::nan("")}}), std::invalid_argument);
  EXPECT_THROW(ImpulseSequence(std::vector<Impulse>{}), std::invalid_argument);
}

TEST(ImpulseSequence, ShiftAndNormalize) {
  ImpulseSequence s({{0.0, 1.0}, {1.0, 3.0}});
  ImpulseSequence n = s.normalized();
  EXPECT_DOUBLE_EQ(n.gain(), 1.0);
  EXPECT_DOUBLE_EQ(n[1].amplitude, 0.75);
  ImpulseSequence d = s.shifted(0.25);
  EXPECT_DOUBLE_EQ(d[0].time_s, 0.25);
  EXPECT_DOUBLE_EQ(d.centroid_s(), s.centroid_s() + 0.25);
  EXPECT_THROW(s.shifted(-0.5), std::invalid_argument);
}
