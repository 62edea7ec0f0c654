#pragma once
// Helpers shared by the geometry tests.

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "quell/geometry/segment.hpp"

namespace quell::geometry::test {

// The message of the std::invalid_argument thrown by f, or "<no exception>".
template <class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no exception>";
}

inline ::testing::AssertionResult near(const Point& a, const Point& b, double tol) {
  if ((a - b).norm() <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "(" << a.x() << ", " << a.y() << ") vs (" << b.x() << ", "
                                       << b.y() << "): |diff| = " << (a - b).norm() << " > " << tol;
}

}  // namespace quell::geometry::test

// Expects `statement` to throw std::invalid_argument with exactly `message`.
#define EXPECT_INVALID(statement, message) \
  EXPECT_EQ(::quell::geometry::test::message_of([&] { (void)(statement); }), message)
