#pragma once
// Seeded property cases: each case builds its own std::mt19937 from a file's base seed plus the
// case number, and SCOPED_TRACE(trace(what, seed, case)) prints both, so a failure reruns alone.

#include <cstdint>
#include <random>
#include <string>

namespace quell_test {

// One draw of std::uniform_real_distribution<double>(lo, hi) from rng.
inline double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// "<what> seed=<seed + c> case=<c>", for SCOPED_TRACE in case c of a file seeded with seed.
inline std::string trace(const char* what, std::uint32_t seed, int c) {
  return std::string(what) + " seed=" + std::to_string(seed + static_cast<std::uint32_t>(c)) +
         " case=" + std::to_string(c);
}

}  // namespace quell_test
