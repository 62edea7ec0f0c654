#pragma once
// Points in the plane: comparison with a tolerance and unit vectors by angle.
// Needs quell::geometry (the including test links it).

#include <gtest/gtest.h>

#include <cmath>

#include "quell/geometry/segment.hpp"

namespace quell_test {

inline ::testing::AssertionResult near(const quell::geometry::Point& a,
                                       const quell::geometry::Point& b, double tol) {
  if ((a - b).norm() <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "(" << a.x() << ", " << a.y() << ") vs (" << b.x() << ", "
                                       << b.y() << "): |diff| = " << (a - b).norm() << " > " << tol;
}

// The unit vector at `angle` radians from +x.
inline quell::geometry::Point unit(double angle) {
  return quell::geometry::Point(std::cos(angle), std::sin(angle));
}

}  // namespace quell_test
