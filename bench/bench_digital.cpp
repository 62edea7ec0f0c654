// Digital shapers: the exact (minimum-length grid) design against the continuous design of the
// same shaper in the same process, and the cheap conversions against the same baseline.

#include <vector>

#include <benchmark/benchmark.h>

#include "quell/shaping/design.hpp"
#include "quell/shaping/digital.hpp"
#include "ratio.hpp"

namespace {

using quell::shaping::DigitalMethod;
using quell::shaping::Family;
using quell::shaping::Mode;
using quell::shaping::MultiMode;

quell::shaping::ShaperSpec spec_for(const Mode& m) {
  quell::shaping::ShaperSpec s;
  s.mode = m;
  return s;
}

// The report's cases: ZVD at 2.88 Hz / 10 Hz, and the rotary table (2.34 Hz zeta 0.10,
// 3.90 Hz zeta 0.01) at 250 Hz, one mode and both modes together.
struct Case {
  std::vector<Mode> modes;
  MultiMode multi;
  double dt_s;
};
const std::vector<Case>& cases() {
  static const std::vector<Case> c{{{{2.88, 0.0}}, MultiMode::kConvolve, 0.1},
                                   {{{2.34, 0.10}}, MultiMode::kConvolve, 0.004},
                                   {{{2.34, 0.10}, {3.90, 0.01}}, MultiMode::kDirect, 0.004}};
  return c;
}

void BM_Digital_ContinuousZvd(benchmark::State& state) {
  for (auto _ : state)
    for (const Case& c : cases()) {
      auto s = quell::shaping::design(Family::kZvd, c.modes, c.multi, spec_for(c.modes[0]));
      benchmark::DoNotOptimize(s);
    }
}

void run_digital(benchmark::State& state, DigitalMethod method) {
  for (auto _ : state)
    for (const Case& c : cases()) {
      auto d = quell::shaping::design_digital(Family::kZvd, c.modes, c.multi, spec_for(c.modes[0]),
                                              c.dt_s, method);
      benchmark::DoNotOptimize(d);
    }
}
// The grid solve alone (exact_digital), without the conversions' per-mode report.
void BM_Digital_ExactSolveZvd(benchmark::State& state) {
  for (auto _ : state)
    for (const Case& c : cases()) {
      quell::shaping::GridConstraints gc;
      gc.modes = c.modes;
      gc.derivatives = 1;
      auto e = quell::shaping::exact_digital(gc, c.dt_s);
      benchmark::DoNotOptimize(e);
    }
}
void BM_Digital_ExactZvd(benchmark::State& s) {
  run_digital(s, DigitalMethod::kExact);
}
void BM_Digital_MatrixZvd(benchmark::State& s) {
  run_digital(s, DigitalMethod::kMatrix);
}
void BM_Digital_SplitZvd(benchmark::State& s) {
  run_digital(s, DigitalMethod::kSplit);
}

BENCHMARK(BM_Digital_ContinuousZvd)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Digital_ExactSolveZvd)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Digital_ExactZvd)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Digital_MatrixZvd)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Digital_SplitZvd)->Unit(benchmark::kMicrosecond);

const bool r0 = quell::bench::register_ratio(
    {"BM_Digital_ExactSolveZvd", "BM_Digital_ContinuousZvd",
     "exact grid solve (NNLS, minimum N) vs continuous design, report's three cases"});
const bool r1 = quell::bench::register_ratio(
    {"BM_Digital_ExactZvd", "BM_Digital_ContinuousZvd",
     "design_digital exact (solve + residual, cancelled frequency, insensitivity) vs continuous"});
const bool r2 = quell::bench::register_ratio({"BM_Digital_MatrixZvd", "BM_Digital_ContinuousZvd",
                                              "design_digital matrix (with report) vs continuous"});
const bool r3 = quell::bench::register_ratio({"BM_Digital_SplitZvd", "BM_Digital_ContinuousZvd",
                                              "design_digital split (with report) vs continuous"});

}  // namespace
