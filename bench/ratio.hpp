#pragma once
// Pairs a benchmark with the baseline it is reported against (see bench_main.cpp).

#include <string>
#include <vector>

namespace quell::bench {

struct RatioPair {
  std::string name;      // benchmark measured
  std::string baseline;  // benchmark it is divided by
  std::string meaning;   // what the ratio says
};

/// Registers a pair; call from a static initialiser next to the benchmarks.
bool register_ratio(RatioPair pair);
const std::vector<RatioPair>& ratios();

}  // namespace quell::bench
