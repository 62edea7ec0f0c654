// Simulation: the specialised 2x2-per-mode stepper against a generic dense Eigen state-space
// step of the same discretised system.

#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Dense>

#include "quell/dynamics/simulate.hpp"
#include "ratio.hpp"

namespace {

quell::Signal command(std::size_t n) {
  quell::Signal s{0.0, 1e-3, std::vector<double>(n)};
  for (std::size_t k = 0; k < n; ++k) s.values[k] = std::sin(1e-3 * static_cast<double>(k));
  return s;
}

const quell::dynamics::AxisModel kAxis{{{1.0, 0.05, 0.6}, {3.3, 0.02, 0.4}},
                                       quell::dynamics::ModeForm::kSpringDamper};

void BM_SimulateTwoModeAxis(benchmark::State& state) {
  const auto u = command(100000);
  for (auto _ : state) benchmark::DoNotOptimize(quell::dynamics::simulate(kAxis, u));
  state.SetItemsProcessed(state.iterations() * 100000);
}
BENCHMARK(BM_SimulateTwoModeAxis);

void BM_Baseline_DenseStateSpace(benchmark::State& state) {
  const auto u = command(100000);
  // Same order (4 states), dense dynamic matrices; random but stable values: the cost, not the
  // answer, is what is compared.
  Eigen::MatrixXd phi = Eigen::MatrixXd::Identity(4, 4) * 0.999;
  Eigen::VectorXd g0 = Eigen::VectorXd::Constant(4, 1e-3), g1 = Eigen::VectorXd::Constant(4, 1e-4);
  Eigen::RowVectorXd c = Eigen::RowVectorXd::Constant(4, 0.25);
  std::vector<double> y(u.size());
  for (auto _ : state) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(4);
    for (std::size_t k = 1; k < u.size(); ++k) {
      x = phi * x + g0 * u.values[k - 1] + g1 * (u.values[k] - u.values[k - 1]);
      y[k] = c * x;
    }
    benchmark::DoNotOptimize(y.data());
  }
  state.SetItemsProcessed(state.iterations() * 100000);
}
BENCHMARK(BM_Baseline_DenseStateSpace);

const bool r =
    quell::bench::register_ratio({"BM_SimulateTwoModeAxis", "BM_Baseline_DenseStateSpace",
                                  "specialised modal stepper vs dense Eigen step"});

}  // namespace
