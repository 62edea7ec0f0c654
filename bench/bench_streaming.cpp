// The real-time streaming shaper per sample against offline convolution of the same signal with
// the same shaper (shaping::apply, the whole record at once), for 2, 3, 5, 9 and 25 impulses on
// the sample grid; and the profile tuning functions against building the untuned move.

#include <cmath>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "quell/core/signal.hpp"
#include "quell/profiles/tuning.hpp"
#include "quell/shaping/apply.hpp"
#include "quell/shaping/streaming.hpp"
#include "ratio.hpp"

namespace {

constexpr std::size_t kSamples = 100000;
constexpr double kDt = 1e-3;

quell::Signal command() {
  quell::Signal s{0.0, kDt, std::vector<double>(kSamples)};
  for (std::size_t k = 0; k < kSamples; ++k)
    s.values[k] = std::sin(1e-3 * static_cast<double>(k)) * 0.1;
  return s;
}

/// n equal impulses 37 samples apart (unity gain), on the grid.
quell::shaping::ImpulseSequence grid_shaper(int n) {
  std::vector<quell::shaping::Impulse> imps;
  for (int i = 0; i < n; ++i) imps.push_back({37.0 * i * kDt, 1.0 / n});
  return quell::shaping::ImpulseSequence(imps);
}

void BM_StreamingShaper(benchmark::State& state) {
  const auto u = command();
  quell::shaping::StreamingShaper s(grid_shaper(static_cast<int>(state.range(0))), kDt);
  std::vector<double> y(kSamples);
  for (auto _ : state) {
    s.reset(u.values.front());
    for (std::size_t k = 0; k < kSamples; ++k) y[k] = s.step(u.values[k]);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kSamples));
}
BENCHMARK(BM_StreamingShaper)->Arg(2)->Arg(3)->Arg(5)->Arg(9)->Arg(25);

void BM_Baseline_OfflineApply(benchmark::State& state) {
  const auto u = command();
  const auto seq = grid_shaper(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(quell::shaping::apply(seq, u));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kSamples));
}
BENCHMARK(BM_Baseline_OfflineApply)->Arg(2)->Arg(3)->Arg(5)->Arg(9)->Arg(25);

void BM_TuneTrapezoid(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(quell::profiles::tune_trapezoidal(0.3, 0.5, 2.0, 7.3));
}
BENCHMARK(BM_TuneTrapezoid);

void BM_TuneSCurve(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(quell::profiles::tune_s_curve(0.3, 0.5, 2.0, 40.0, 7.3));
}
BENCHMARK(BM_TuneSCurve);

void BM_TuneParabolic(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(quell::profiles::tune_parabolic(0.3, 0.5, 2.0, 40.0, 7.3));
}
BENCHMARK(BM_TuneParabolic);

void BM_Baseline_SCurveProfile(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(quell::profiles::MoveProfile::s_curve(0.3, 0.5, 2.0, 40.0));
}
BENCHMARK(BM_Baseline_SCurveProfile);

const bool registered = [] {
  for (const char* n : {"2", "3", "5", "9", "25"}) {
    quell::bench::register_ratio(
        {std::string("BM_StreamingShaper/") + n, std::string("BM_Baseline_OfflineApply/") + n,
         std::string("streaming vs offline apply, ") + n + " impulses (lower is better)"});
  }
  for (const char* n : {"BM_TuneTrapezoid", "BM_TuneSCurve", "BM_TuneParabolic"})
    quell::bench::register_ratio(
        {n, "BM_Baseline_SCurveProfile", "tuning vs building one untuned S-curve"});
  return true;
}();

}  // namespace
