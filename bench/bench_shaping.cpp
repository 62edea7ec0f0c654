// Shaping a command: the sparse impulse convolution (exact, interpolating) against a dense FIR
// of the same shaper rounded to the sample grid (what a naive filter would do).

#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

#include "quell/core/signal.hpp"
#include "quell/shaping/apply.hpp"
#include "quell/shaping/closed_form.hpp"
#include "quell/shaping/hump_ei.hpp"
#include "ratio.hpp"

namespace {

quell::Signal command(std::size_t n) {
  quell::Signal s{0.0, 1e-3, std::vector<double>(n)};
  for (std::size_t k = 0; k < n; ++k) s.values[k] = std::sin(1e-3 * static_cast<double>(k)) * 0.1;
  return s;
}

void BM_ApplyShaperSparse(benchmark::State& state) {
  const auto u = command(100000);
  const auto s = quell::shaping::zvd(1.0, 0.05);
  for (auto _ : state) benchmark::DoNotOptimize(quell::shaping::apply(s, u));
  state.SetItemsProcessed(state.iterations() * 100000);
}
BENCHMARK(BM_ApplyShaperSparse);

void BM_Baseline_DenseFir(benchmark::State& state) {
  const auto u = command(100000);
  const auto s = quell::shaping::zvd(1.0, 0.05);
  // Dense kernel over the shaper's duration at the sample rate.
  const auto taps = static_cast<std::size_t>(std::ceil(s.last_time_s() / u.dt_s)) + 1;
  std::vector<double> h(taps, 0.0);
  for (const auto& i : s.impulses())
    h[static_cast<std::size_t>(std::lround(i.time_s / u.dt_s))] += i.amplitude;
  std::vector<double> y(u.size() + taps - 1);
  for (auto _ : state) {
    std::fill(y.begin(), y.end(), 0.0);
    for (std::size_t k = 0; k < y.size(); ++k) {
      double acc = 0.0;
      for (std::size_t j = 0; j < taps; ++j) {
        if (j > k) break;
        const std::size_t idx = k - j;
        acc += h[j] * u.values[idx < u.size() ? idx : u.size() - 1];
      }
      y[k] = acc;
    }
    benchmark::DoNotOptimize(y.data());
  }
  state.SetItemsProcessed(state.iterations() * 100000);
}
BENCHMARK(BM_Baseline_DenseFir);

void BM_DesignEiSolved(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(quell::shaping::solve_hump_ei(1, 1.0, 0.1, 0.05));
}
BENCHMARK(BM_DesignEiSolved);

void BM_DesignEi3Solved(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(quell::shaping::solve_hump_ei(3, 1.0, 0.1, 0.05));
}
BENCHMARK(BM_DesignEi3Solved);

void BM_Baseline_EiClosedForm(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(quell::shaping::ei_undamped(1.0, 0.05));
}
BENCHMARK(BM_Baseline_EiClosedForm);

const bool r1 =
    quell::bench::register_ratio({"BM_ApplyShaperSparse", "BM_Baseline_DenseFir",
                                  "sparse exact shaping vs dense rounded FIR (lower is better)"});
const bool r2 =
    quell::bench::register_ratio({"BM_DesignEiSolved", "BM_Baseline_EiClosedForm",
                                  "cost of solving damped EI vs the undamped closed form"});
const bool r3 =
    quell::bench::register_ratio({"BM_DesignEi3Solved", "BM_Baseline_EiClosedForm",
                                  "cost of solving damped 3-hump EI vs the EI closed form"});

}  // namespace
