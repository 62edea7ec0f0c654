#pragma once
/// Results of computations that can legitimately find no solution.
///
/// Bad input throws (see validate.hpp). Valid input for which no solution exists
/// (infeasible constraints, a band that does not exist, a planner that finds no
/// path) returns an Expected holding a NoSolution with a human-readable reason.

#include <string>
#include <utility>

#include <tl/expected.hpp>

namespace quell {

struct NoSolution {
  std::string reason;
};

template <class T>
using Expected = tl::expected<T, NoSolution>;

inline tl::unexpected<NoSolution> no_solution(std::string reason) {
  return tl::unexpected<NoSolution>(NoSolution{std::move(reason)});
}

}  // namespace quell
