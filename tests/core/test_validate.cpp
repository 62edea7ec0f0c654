#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "quell/core/validate.hpp"
#include "quell_test/message.hpp"

namespace {

using quell_test::message_of;

TEST(Validate, PositiveNamesFunctionParameterValueUnitAndRule) {
  auto msg =
      message_of([] { quell::require_positive("shaping::design_zv", "frequency_hz", -3.0, "Hz"); });
  EXPECT_EQ(msg, "shaping::design_zv: frequency_hz = -3 Hz must be finite and > 0");
}

TEST(Validate, NanAndInfinityAreRejected) {
  EXPECT_THROW(quell::require_positive("f", "x", std::nan(""), "m"), std::invalid_argument);
  EXPECT_THROW(quell::require_finite("f", "x", std::numeric_limits<double>::infinity()),
               std::invalid_argument);
  EXPECT_THROW(quell::require_non_negative("f", "x", -1e-300), std::invalid_argument);
  EXPECT_NO_THROW(quell::require_non_negative("f", "x", 0.0));
  EXPECT_NO_THROW(quell::require_positive("f", "x", 1e-300));
}

TEST(Validate, DampingIsHalfOpenUnitInterval) {
  EXPECT_NO_THROW(quell::require_damping("f", "zeta", 0.0));
  EXPECT_NO_THROW(quell::require_damping("f", "zeta", 0.999));
  auto msg = message_of([] { quell::require_damping("g", "zeta", 1.0); });
  EXPECT_EQ(msg, "g: zeta = 1 must be finite and in [0, 1)");
  EXPECT_THROW(quell::require_damping("f", "zeta", -0.01), std::invalid_argument);
}

TEST(Validate, NumbersRoundTrip) {
  EXPECT_EQ(quell::format_number(0.1), "0.1");
  EXPECT_EQ(quell::format_number(2.0), "2");
  EXPECT_EQ(std::stod(quell::format_number(1.0 / 3.0)), 1.0 / 3.0);
}

}  // namespace

TEST(Validate, ParseNumberTakesWholeTokensOnly) {
  EXPECT_DOUBLE_EQ(quell::parse_number("f", "x", " 2.5 "), 2.5);
  EXPECT_DOUBLE_EQ(quell::parse_number("f", "x", "-1e-3"), -1e-3);
  for (const char* bad : {"", "1x", "x1", "1 2", "1,5"}) {
    try {
      (void)quell::parse_number("f", "x", bad);
      ADD_FAILURE() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), std::string("f: x = '") + bad + "' is not a number");
    }
  }
}
