// Local sweep runner: child processes, skip/restart, progress and ETA (sweep_runner.h).
#include "gairl/experiment/sweep_runner.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <thread>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/pipeline/run_stages.h"

namespace gairl {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

void write_json(const fs::path& path, const nlohmann::json& j) {
  write_file_atomic(path, j.dump(2) + "\n");  // a reader never sees half a file
}

// fork + exec with stdout/stderr to `log_path`. The child gets SIGKILL when the sweep dies, so a
// killed sweep leaves no orphan training on the machine.
pid_t spawn(const std::vector<std::string>& argv, const fs::path& log_path) {
  std::vector<char*> cargv;
  for (const std::string& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  const int log_fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) throw IoError(fmt::format("{}: cannot be written", log_path.string()));
  const int null_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(log_fd);
    if (null_fd >= 0) ::close(null_fd);
    throw Error(fmt::format("sweep: fork failed: {}", std::strerror(errno)));
  }
  if (pid == 0) {
    // Only async-signal-safe calls until exec.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);  // the sweep died before prctl took effect
    if (null_fd >= 0) ::dup2(null_fd, 0);
    ::dup2(log_fd, 1);
    ::dup2(log_fd, 2);
    ::execv(cargv[0], cargv.data());
    const char msg[] = "sweep: exec failed\n";
    (void)!::write(2, msg, sizeof msg - 1);
    ::_exit(127);
  }
  ::close(log_fd);
  if (null_fd >= 0) ::close(null_fd);
  return pid;
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) return fmt::format("exit {}", WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return fmt::format("killed by signal {}", WTERMSIG(status));
  return "stopped";
}

std::string last_line(const fs::path& path) {
  std::ifstream f(path);
  std::string line, last;
  while (std::getline(f, line))
    if (!line.empty()) last = line;
  return last;
}

}  // namespace

std::filesystem::path self_executable() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw IoError("sweep: /proc/self/exe cannot be read; give the gairl program explicitly");
  return p;
}

double sweep_eta_s(const std::vector<double>& fresh_walls,
                   const std::vector<double>& running_elapsed, size_t queued, int jobs) {
  if (fresh_walls.empty()) return -1;
  double per_run = 0;
  for (double w : fresh_walls) per_run += w;
  per_run /= static_cast<double>(fresh_walls.size());
  for (double e : running_elapsed) per_run = std::max(per_run, e);
  double work = static_cast<double>(queued) * per_run;
  for (double e : running_elapsed) work += per_run - e;
  return work / std::max(1, jobs);
}

SweepCorePlan plan_sweep_cores(int available, int cores, int processes, int threads,
                               bool oversubscribe) {
  if (processes < 1) throw ConfigError(fmt::format("--jobs must be >= 1 (got {})", processes));
  if (threads < 0)
    throw ConfigError(fmt::format("--threads-per-run must be >= 1 (got {})", threads));
  if (cores < 0) throw ConfigError(fmt::format("--cores must be >= 1 (got {})", cores));
  available = std::max(1, available);
  SweepCorePlan p;
  p.cores = cores > 0 ? cores : available;
  p.processes = processes;
  p.threads = threads > 0 ? threads : std::max(1, p.cores / processes);
  if (oversubscribe) return p;
  if (p.cores > available)
    throw ConfigError(fmt::format(
        "--cores {}: this process may use {} core{} (affinity and cgroup limits); use --cores {} "
        "or less, or --oversubscribe",
        p.cores, available, available == 1 ? "" : "s", available));
  if (static_cast<int64_t>(p.processes) * p.threads > p.cores)
    throw ConfigError(fmt::format(
        "--jobs {} × --threads-per-run {} = {} threads on {} core{}: --jobs × --threads-per-run "
        "must be <= the cores (--cores), or give --oversubscribe",
        p.processes, p.threads, static_cast<int64_t>(p.processes) * p.threads, p.cores,
        p.cores == 1 ? "" : "s"));
  return p;
}

std::string describe_core_plan(const SweepCorePlan& p) {
  return fmt::format("{} run{} at a time × {} thread{} each on {} core{}", p.processes,
                     p.processes == 1 ? "" : "s", p.threads, p.threads == 1 ? "" : "s", p.cores,
                     p.cores == 1 ? "" : "s");
}

std::string format_duration(double s) {
  if (!(s >= 0)) return "?";
  const long t = static_cast<long>(s + 0.5);
  if (t >= 3600) return fmt::format("{}h{:02d}m", t / 3600, static_cast<int>(t % 3600 / 60));
  if (t >= 60) return fmt::format("{}m{:02d}s", t / 60, static_cast<int>(t % 60));
  return fmt::format("{}s", t);
}

bool run_finished(const fs::path& dir) {
  const nlohmann::json j = read_json_file_or_null(dir / "summary.json");
  return j.is_object() && j.contains("agents") && j["agents"].is_object();
}

namespace {

// One sweep's runs as the local runner drives them: which are finished already, which run now
// (child processes by pid) and which wait, with the counts and the ETA it logs.
class SweepScheduler {
 public:
  SweepScheduler(const SweepGrid& grid, const SweepRunOptions& o)
      : grid_(grid),
        o_(o),
        log_(o.log ? o.log : [](const std::string& s) { std::fprintf(stderr, "%s\n", s.c_str()); }),
        program_(o.program.empty() ? std::vector<std::string>{self_executable().string()}
                                   : o.program),
        t0_(Clock::now()),
        last_progress_(t0_) {
    result_.runs.resize(grid.runs.size());
  }

  SweepRunResult run() {
    fs::create_directories(grid_.out);
    write_json(grid_.out / ("sweep-" + grid_.name + ".json"), grid_.meta);
    sort_out_finished_runs();
    log_(fmt::format("sweep {}: {} runs, {} finished already, {} to run, {}, in {}", grid_.name,
                     grid_.runs.size(), result_.skipped, pending_.size(),
                     describe_core_plan(o_.plan), grid_.out.string()));
    while (next_ < pending_.size() || !running_.empty()) {
      if (o_.stop_requested && o_.stop_requested()) {
        stop_running_children();
        return result_;
      }
      while (next_ < pending_.size() && static_cast<int>(running_.size()) < o_.plan.processes)
        start(pending_[next_++]);
      const bool changed = reap_finished_children();
      if (changed || seconds(Clock::now() - last_progress_) >= o_.progress_every_s) progress();
      if (!running_.empty()) std::this_thread::sleep_for(std::chrono::duration<double>(o_.poll_s));
    }
    if (pending_.empty()) progress();
    return result_;
  }

 private:
  struct Running {
    size_t index;
    Clock::time_point start;
  };

  // Runs whose folder holds a finished run are skipped, or a conflict when that run was made
  // with other arguments; the others wait in `pending_`.
  void sort_out_finished_runs() {
    for (size_t i = 0; i < grid_.runs.size(); ++i) {
      const RunSpec& r = grid_.runs[i];
      RunReport& rep = result_.runs[i];
      rep.name = r.name;
      if (!run_finished(r.dir)) {
        pending_.push_back(i);
        continue;
      }
      // A finished folder counts only if it was made with the same arguments.
      const nlohmann::json prev = read_json_file_or_null(r.dir / "run.json");
      // (--jobs aside: a run's results do not depend on its threads.)
      if (prev.is_object() && prev.contains("args") &&
          run_identity_args(prev["args"]) != run_identity_args(r.args(o_.plan.threads))) {
        rep.outcome = RunOutcome::kConflict;
        rep.detail = fmt::format(
            "{} holds a finished run with other arguments (see its run.json); remove it or use "
            "another out folder",
            r.dir.string());
        ++result_.failed;
        log_(fmt::format("sweep: conflict: {}", rep.detail));
      } else {
        rep.outcome = RunOutcome::kSkipped;
        ++result_.skipped;
      }
    }
  }

  void start(size_t i) {
    const RunSpec& r = grid_.runs[i];
    RunReport& rep = result_.runs[i];
    if (fs::exists(r.dir / "run.json")) {
      // An unfinished run (killed or failed): `gairl run --resume` (in every run's arguments)
      // keeps the agents it finished and trains the others.
      rep.resumed = true;
      log_(fmt::format("sweep: {} was unfinished ({}); resuming it", r.name, run_progress(r.dir)));
    }
    fs::create_directories(r.dir);
    write_json(r.dir / "run.json", r.to_json(o_.plan.threads));
    std::vector<std::string> argv = program_;
    for (const std::string& a : r.args(o_.plan.threads)) argv.push_back(a);
    const pid_t pid = spawn(argv, r.dir / "run.log");
    running_[pid] = {i, Clock::now()};
    log_(fmt::format("sweep: started {} (pid {})", r.name, pid));
  }

  // Records every child that has ended since the last look; true when one has.
  bool reap_finished_children() {
    bool changed = false;
    for (auto it = running_.begin(); it != running_.end();) {
      int status = 0;
      const pid_t got = ::waitpid(it->first, &status, WNOHANG);
      if (got == 0) {
        ++it;
        continue;
      }
      record_end(it->second, got, status);
      it = running_.erase(it);
      changed = true;
    }
    return changed;
  }

  // stop_requested: SIGTERM to every running run, each waited for and reported "interrupted";
  // the runs not started yet are kNotStarted.
  void stop_running_children() {
    result_.interrupted = true;
    for (size_t k = next_; k < pending_.size(); ++k)
      result_.runs[pending_[k]].outcome = RunOutcome::kNotStarted;
    for (const auto& [pid, run] : running_) ::kill(pid, SIGTERM);
    for (const auto& [pid, run] : running_) {
      int status = 0;
      (void)::waitpid(pid, &status, 0);
      RunReport& rep = result_.runs[run.index];
      rep.outcome = RunOutcome::kFailed;
      rep.detail = "interrupted";
      rep.wall_s = seconds(Clock::now() - run.start);
      ++result_.failed;
      log_(fmt::format("sweep: interrupted {}; the next sweep continues it", rep.name));
    }
    running_.clear();
  }

  void record_end(const Running& run, pid_t got, int status) {
    const RunSpec& r = grid_.runs[run.index];
    RunReport& rep = result_.runs[run.index];
    rep.wall_s = seconds(Clock::now() - run.start);
    const bool ok = got > 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (ok && run_finished(r.dir)) {
      rep.outcome = RunOutcome::kDone;
      ++result_.done;
      if (!rep.resumed) fresh_walls_.push_back(rep.wall_s);
      log_(fmt::format("sweep: finished {} in {}", r.name, format_duration(rep.wall_s)));
    } else {
      rep.outcome = RunOutcome::kFailed;
      rep.detail = got < 0 ? "lost (waitpid failed)"
                   : ok    ? "exit 0 without a complete summary.json"
                           : describe_status(status);
      ++result_.failed;
      const std::string last = last_line(r.dir / "run.log");
      log_(fmt::format("sweep: FAILED {} ({}); log {}{}", r.name, rep.detail,
                       (r.dir / "run.log").string(), last.empty() ? "" : ": " + last));
    }
  }

  void progress() {
    const size_t left = pending_.size() - next_;
    std::vector<double> elapsed;
    for (const auto& [pid, run] : running_) elapsed.push_back(seconds(Clock::now() - run.start));
    const double eta_s = sweep_eta_s(fresh_walls_, elapsed, left, o_.plan.processes);
    const std::string eta = eta_s >= 0          ? format_duration(eta_s)
                            : result_.done == 0 ? "unknown until a run finishes"
                                                : "unknown until a run started afresh finishes";
    log_(
        fmt::format("sweep {}: {}/{} finished ({} skipped, {} failed), {} running, {} queued; "
                    "elapsed {}, ETA {}",
                    grid_.name, result_.skipped + result_.done + result_.failed, grid_.runs.size(),
                    result_.skipped, result_.failed, running_.size(), left,
                    format_duration(seconds(Clock::now() - t0_)), eta));
    last_progress_ = Clock::now();
    if (o_.progress)
      o_.progress(result_.skipped + result_.done + result_.failed,
                  static_cast<int>(grid_.runs.size()));
  }

  const SweepGrid& grid_;
  const SweepRunOptions& o_;
  const std::function<void(const std::string&)> log_;
  const std::vector<std::string> program_;
  SweepRunResult result_;
  std::vector<size_t> pending_;  // indices into grid_.runs, in order
  size_t next_ = 0;              // the next of pending_ to start
  std::map<pid_t, Running> running_;
  std::vector<double> fresh_walls_;  // of runs this sweep finished from scratch (for the ETA)
  const Clock::time_point t0_;
  Clock::time_point last_progress_;
};

}  // namespace

SweepRunResult run_sweep(const SweepGrid& grid, const SweepRunOptions& o) {
  if (o.plan.processes < 1)
    throw ConfigError(fmt::format("--jobs must be >= 1 (got {})", o.plan.processes));
  if (o.plan.threads < 1)
    throw ConfigError(fmt::format("--threads-per-run must be >= 1 (got {})", o.plan.threads));
  return SweepScheduler(grid, o).run();
}

}  // namespace gairl
