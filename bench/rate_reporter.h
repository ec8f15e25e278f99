// A console reporter that also keeps each benchmark's `steps_per_s` counter, so a program can
// print a comparison line (environment against raw physics, say) after the usual table.
#pragma once

#include <benchmark/benchmark.h>

#include <map>
#include <string>
#include <vector>

namespace gairl {

class RateReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs)
      if (r.run_type == Run::RT_Iteration && !r.error_occurred && r.counters.count("steps_per_s"))
        rate_[r.benchmark_name()] = r.counters.at("steps_per_s").value;
  }
  // The steps_per_s of the named benchmark, or 0 when it did not run.
  double rate(const std::string& name) const {
    auto it = rate_.find(name);
    return it == rate_.end() ? 0.0 : it->second;
  }

 private:
  std::map<std::string, double> rate_;
};

// Runs the registered benchmarks with a RateReporter, then `summary` on it; main()'s status.
template <class Summary>
int run_benchmarks(int argc, char** argv, Summary summary) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RateReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  summary(reporter);
  benchmark::Shutdown();
  return 0;
}

}  // namespace gairl
