#include <stdexcept>

#include <gtest/gtest.h>

#include "quell/core/signal.hpp"

TEST(Signal, InterpolatesLinearlyAndHoldsOutside) {
  quell::Signal s{1.0, 0.5, {0.0, 1.0, 3.0}};
  EXPECT_DOUBLE_EQ(s.end_s(), 2.0);
  EXPECT_DOUBLE_EQ(s.at(0.0), 0.0);
  EXPECT_DOUBLE_EQ(s.at(1.25), 0.5);
  EXPECT_DOUBLE_EQ(s.at(1.75), 2.0);
  EXPECT_DOUBLE_EQ(s.at(9.0), 3.0);
}

TEST(Signal, ValidateNamesTheBadSample) {
  quell::Signal s{0.0, 0.1, {0.0, std::numeric_limits<double>::quiet_NaN()}};
  try {
    s.validate("test", "command");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "test: command[1] = nan must be finite");
  }
  quell::Signal bad_dt{0.0, 0.0, {1.0}};
  EXPECT_THROW(bad_dt.validate("test", "command"), std::invalid_argument);
}

TEST(Trajectory, AxesMustAgreeInLength) {
  quell::Trajectory t{0.0, 0.01, {{0.0, 1.0}, {0.0}}};
  EXPECT_THROW(t.validate("test", "trajectory"), std::invalid_argument);
  t.axes[1].push_back(2.0);
  EXPECT_NO_THROW(t.validate("test", "trajectory"));
  EXPECT_EQ(t.axis(1).values[1], 2.0);
}
