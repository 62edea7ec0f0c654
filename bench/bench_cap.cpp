// Constant-amplitude (bang-bang) shaper design over a grid of move distances: warm start (ZV
// closed form, Newton from the report's published switch times) against cold start
// (continuation in distance from the published shaper), and the multi-start search that
// needs no published data; plus the exact two-mass simulation of one shaped move.

#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

#include "quell/dynamics/two_mass.hpp"
#include "quell/shaping/cap.hpp"
#include "ratio.hpp"

namespace {

using quell::shaping::CapFamily;
using quell::shaping::CapSpec;
using quell::shaping::SolverStart;

// The benchmark plant (m1 = m2 = k = 1, u_max = 1) with distances inside the published
// branches of all three families.
std::vector<CapSpec> grid() {
  std::vector<CapSpec> specs;
  const quell::dynamics::TwoMassModel m;
  for (CapFamily f : {CapFamily::kZv, CapFamily::kZvd, CapFamily::kEi})
    for (double x : {0.05, 0.2, 0.5, 0.8, 1.0, 1.5, 2.5, 4.0}) {
      CapSpec s;
      s.family = f;
      s.frequency_hz = m.flexible_frequency_hz();
      s.total_mass_kg = m.total_mass_kg();
      s.distance_m = x;
      specs.push_back(s);
    }
  return specs;
}

void run(benchmark::State& state, SolverStart start) {
  const auto specs = grid();
  std::size_t solved = 0;
  for (auto _ : state) {
    solved = 0;
    for (const CapSpec& s : specs) solved += quell::shaping::design_cap(s, start) ? 1 : 0;
  }
  state.counters["cases"] = static_cast<double>(specs.size());
  state.counters["solved"] = static_cast<double>(solved);
}

void BM_Cap_Warm(benchmark::State& s) {
  run(s, SolverStart::kWarm);
}
void BM_Cap_Cold(benchmark::State& s) {
  run(s, SolverStart::kCold);
}
void BM_Cap_Search(benchmark::State& state) {
  const auto specs = grid();
  std::size_t solved = 0;
  for (auto _ : state) {
    solved = 0;
    for (const CapSpec& s : specs) solved += quell::shaping::search_cap(s) ? 1 : 0;
  }
  state.counters["solved"] = static_cast<double>(solved);
}

// One shaped EI move simulated at 1 ms over twice its length (about 12,000 exact samples).
void BM_Cap_SimulateTwoMass(benchmark::State& state) {
  const quell::dynamics::TwoMassModel m;
  CapSpec spec;
  spec.family = CapFamily::kEi;
  spec.frequency_hz = m.flexible_frequency_hz();
  spec.total_mass_kg = m.total_mass_kg();
  const auto s = quell::shaping::design_cap(spec);
  quell::dynamics::ForceHistory f;
  double level = 0;
  for (const auto& i : s->switches) f.switches.push_back({i.time_s, level += i.amplitude});
  for (auto _ : state) {
    auto r = quell::dynamics::simulate_two_mass(m, f, 2 * s->move_time_s, 1e-3);
    benchmark::DoNotOptimize(r.x2_m.back());
  }
}

BENCHMARK(BM_Cap_Warm)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Cap_Cold)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Cap_Search)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Cap_SimulateTwoMass)->Unit(benchmark::kMicrosecond);

const bool r1 = quell::bench::register_ratio(
    {"BM_Cap_Warm", "BM_Cap_Cold",
     "CAP ZV/ZVD/EI over 8 distances: closed form / published start vs continuation"});
const bool r2 = quell::bench::register_ratio(
    {"BM_Cap_Warm", "BM_Cap_Search", "CAP design: warm start vs multi-start search"});

}  // namespace
