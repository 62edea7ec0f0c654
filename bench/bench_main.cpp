// Runs every benchmark, then prints each registered ratio (benchmark / baseline) measured in
// this same process, so figures compare like with like on whatever machine runs them.

#include <cstdio>
#include <map>
#include <string>

#include <benchmark/benchmark.h>

#include "ratio.hpp"

namespace quell::bench {

std::vector<RatioPair>& ratio_storage() {
  static std::vector<RatioPair> r;
  return r;
}
bool register_ratio(RatioPair pair) {
  ratio_storage().push_back(std::move(pair));
  return true;
}
const std::vector<RatioPair>& ratios() {
  return ratio_storage();
}

class RecordingReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (r.run_type == Run::RT_Iteration) times_[r.benchmark_name()] = r.GetAdjustedCPUTime();
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> times_;
};

}  // namespace quell::bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  quell::bench::RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf("\nRatios (CPU time of benchmark / baseline, same process):\n");
  for (const auto& p : quell::bench::ratios()) {
    const auto a = reporter.times_.find(p.name), b = reporter.times_.find(p.baseline);
    if (a == reporter.times_.end() || b == reporter.times_.end() || b->second <= 0) continue;
    std::printf("  %-34s / %-34s = %10.4f  (%s)\n", p.name.c_str(), p.baseline.c_str(),
                a->second / b->second, p.meaning.c_str());
  }
  benchmark::Shutdown();
  return 0;
}
