// Contour error: exact nearest-point queries on the arc against a brute-force search over a
// 1000-point polyline approximation of the same circle.

#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

#include "quell/core/units.hpp"
#include "quell/evaluation/contour.hpp"
#include "quell/geometry/shapes.hpp"
#include "ratio.hpp"

namespace {

quell::Trajectory wobbly_circle(std::size_t n) {
  quell::Trajectory t{0.0, 1e-3, {std::vector<double>(n), std::vector<double>(n)}};
  for (std::size_t k = 0; k < n; ++k) {
    const double a = quell::kTwoPi * static_cast<double>(k) / static_cast<double>(n);
    const double r = 1.0 + 0.01 * std::sin(7 * a);
    t.axes[0][k] = r * std::cos(a);
    t.axes[1][k] = r * std::sin(a);
  }
  return t;
}

void BM_ContourErrorCircle(benchmark::State& state) {
  const auto resp = wobbly_circle(10000);
  const auto path = quell::geometry::circle(1.0, 0.0);
  for (auto _ : state) benchmark::DoNotOptimize(quell::evaluation::contour_error(resp, path));
  state.SetItemsProcessed(state.iterations() * 10000);
}
BENCHMARK(BM_ContourErrorCircle);

void BM_Baseline_PolylineBruteForce(benchmark::State& state) {
  const auto resp = wobbly_circle(10000);
  std::vector<double> px(1000), py(1000);
  for (int i = 0; i < 1000; ++i) {
    px[i] = std::cos(quell::kTwoPi * i / 1000.0);
    py[i] = std::sin(quell::kTwoPi * i / 1000.0);
  }
  for (auto _ : state) {
    double worst = 0;
    for (std::size_t k = 0; k < resp.size(); ++k) {
      double best = 1e300;
      for (int i = 0; i < 1000; ++i) {
        const double dx = resp.axes[0][k] - px[i], dy = resp.axes[1][k] - py[i];
        best = std::min(best, dx * dx + dy * dy);
      }
      worst = std::max(worst, best);
    }
    benchmark::DoNotOptimize(worst);
  }
  state.SetItemsProcessed(state.iterations() * 10000);
}
BENCHMARK(BM_Baseline_PolylineBruteForce);

const bool r =
    quell::bench::register_ratio({"BM_ContourErrorCircle", "BM_Baseline_PolylineBruteForce",
                                  "exact arc projection vs 1000-point polyline search"});

}  // namespace
