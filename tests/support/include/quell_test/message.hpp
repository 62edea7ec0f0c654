#pragma once
// Capturing the message of an expected exception.

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace quell_test {

// The what() of the E thrown by f(), or `none` if f returns normally.
template <class E = std::invalid_argument, class F>
std::string message_of(F&& f, const std::string& none = "<no exception>") {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return none;
}

}  // namespace quell_test

// Expects `statement` to throw std::invalid_argument with exactly `message`.
#define EXPECT_INVALID(statement, message) \
  EXPECT_EQ(::quell_test::message_of([&] { (void)(statement); }), message)
