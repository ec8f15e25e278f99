// The threads of `gairl run --jobs N` and the cores it defaults to (see agent_jobs.h).
#include "gairl/pipeline/agent_jobs.h"

#include <fmt/format.h>
#include <sched.h>

#include <Eigen/Core>
#include <algorithm>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <system_error>
#include <thread>

// Each agent's thread computes its own products: Eigen must not start threads of its own
// (it would with OpenMP, oversubscribing the cores the agents already use; -fopenmp is off).
#if defined(EIGEN_HAS_OPENMP) || defined(_OPENMP)
#error "gairl's agents run on threads of their own: build without OpenMP (Eigen single-threaded)"
#endif

namespace gairl {

namespace fs = std::filesystem;

void JobStop::check(const std::string& agent) const {
  if (requested())
    throw AgentStopped(fmt::format("agent {}: stopped, another agent of the run failed", agent));
}

namespace {

// The first error of the jobs, kept for the caller; it requests the stop.
class FirstJobError {
 public:
  explicit FirstJobError(JobStop& stop) : stop_(stop) {}
  void keep(std::exception_ptr e) {
    std::lock_guard<std::mutex> lock(mu_);
    if (!first_) first_ = std::move(e);
    stop_.request();
  }
  void rethrow() const {
    if (first_) std::rethrow_exception(first_);
  }

 private:
  JobStop& stop_;
  std::mutex mu_;
  std::exception_ptr first_;
};

}  // namespace

void run_jobs(int threads, const std::vector<std::function<void()>>& jobs, JobStop& stop) {
  if (threads <= 1 || jobs.size() <= 1) {
    for (const auto& job : jobs) job();
    return;
  }
  FirstJobError error(stop);
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i; !stop.requested() && (i = next.fetch_add(1)) < jobs.size();) {
      try {
        jobs[i]();
      } catch (...) {
        error.keep(std::current_exception());  // (an AgentStopped comes after the first error)
      }
    }
  };
  std::vector<std::thread> pool;
  const size_t n = std::min(jobs.size(), static_cast<size_t>(threads));
  try {
    for (size_t t = 0; t < n; ++t) pool.emplace_back(worker);
  } catch (...) {  // a thread that cannot be started: the run stops as for a failed job
    error.keep(std::current_exception());
  }
  for (std::thread& t : pool) t.join();
  error.rethrow();
}

std::optional<int> cgroup_cpu_max_cores(const std::string& cpu_max) {
  std::istringstream in(cpu_max);
  std::string quota;
  long long period = 0;
  if (!(in >> quota >> period) || period <= 0 || quota == "max") return std::nullopt;
  long long q = 0;
  try {
    size_t used = 0;
    q = std::stoll(quota, &used);
    if (used != quota.size() || q <= 0) return std::nullopt;
  } catch (const std::exception&) {
    return std::nullopt;
  }
  return static_cast<int>(std::max(1LL, (q + period - 1) / period));
}

namespace {

// The tightest cpu.max from this process's cgroup (v2: /proc/self/cgroup's "0::<path>") up to
// the root, or nothing (no cgroup v2, no quota).
std::optional<int> cgroup_cores() {
  std::ifstream self("/proc/self/cgroup");
  std::string line, path;
  while (std::getline(self, line))
    if (line.rfind("0::", 0) == 0) path = line.substr(3);
  if (path.empty()) return std::nullopt;
  const fs::path root = "/sys/fs/cgroup";
  std::optional<int> cores;
  const fs::path rel = fs::path(path).relative_path();
  for (fs::path dir = rel.empty() ? root : root / rel;; dir = dir.parent_path()) {
    std::ifstream f(dir / "cpu.max");
    std::string text;
    if (f && std::getline(f, text))
      if (const std::optional<int> c = cgroup_cpu_max_cores(text); c && (!cores || *c < *cores))
        cores = c;
    if (dir == root || dir.parent_path() == dir) break;
  }
  return cores;
}

}  // namespace

int available_cores() {
  int n = 0;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) n = CPU_COUNT(&set);
  if (n <= 0) n = static_cast<int>(std::thread::hardware_concurrency());
  if (const std::optional<int> quota = cgroup_cores()) n = n > 0 ? std::min(n, *quota) : *quota;
  return std::max(n, 1);
}

}  // namespace gairl
