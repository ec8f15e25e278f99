// `gairl run --jobs N`: the agents after Part 1 on up to N threads. The scheduling only: which
// agent runs where, the stop of the others when one fails, the first error to the caller. What
// the agents share and how it is kept apart is the stage runner's (stage_runner.h) and
// run_gairl's (gairl_trainer.cc).
#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "gairl/core/error.h"

namespace gairl {

// Thrown inside an agent that saw JobStop::requested(): another agent failed first and the run
// ends with that agent's error. Never reaches the caller of run_jobs.
class AgentStopped : public InvalidState {
 public:
  using InvalidState::InvalidState;
};

// The request to stop that the running agents poll (their training loops, once per env step or
// round): set by run_jobs when a job failed.
class JobStop {
 public:
  bool requested() const { return stop_.load(std::memory_order_relaxed); }
  void request() { stop_.store(true, std::memory_order_relaxed); }
  // AgentStopped naming `agent` when a stop was requested.
  void check(const std::string& agent) const;

 private:
  std::atomic<bool> stop_{false};
};

// Runs `jobs` in list order on min(threads, jobs.size()) threads, each job on one thread
// start to end. threads <= 1 (or a single job): one after the other on the calling thread, the
// first error thrown at once (the run as it was before --jobs). Otherwise the first job to throw
// sets `stop`: jobs not started are not started, running ones stop at their next poll (their
// AgentStopped is dropped), every thread is joined, then that first error is rethrown as thrown.
void run_jobs(int threads, const std::vector<std::function<void()>>& jobs, JobStop& stop);

// The cores this process may run on: the CPUs of its affinity mask (sched_getaffinity), capped by
// the cgroup v2 CPU quota (cpu.max of its cgroup and the cgroups above it) when there is one;
// at least 1. `gairl run`'s default --jobs.
int available_cores();

// The cores a cgroup v2 cpu.max allows ("<quota> <period>": ceil(quota / period), at least 1),
// or nothing: "max …" (no limit), or text that is not a cpu.max line.
std::optional<int> cgroup_cpu_max_cores(const std::string& cpu_max);

}  // namespace gairl
