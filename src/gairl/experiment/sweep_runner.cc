// Local sweep runner: child processes, skip/restart, progress and ETA (sweep_runner.h).
#include "gairl/experiment/sweep_runner.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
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

SweepRunResult run_sweep(const SweepGrid& grid, const SweepRunOptions& o) {
  if (o.jobs < 1) throw ConfigError(fmt::format("--jobs must be >= 1 (got {})", o.jobs));
  auto log = o.log ? o.log : [](const std::string& s) { std::fprintf(stderr, "%s\n", s.c_str()); };
  const std::vector<std::string> program =
      o.program.empty() ? std::vector<std::string>{self_executable().string()} : o.program;
  fs::create_directories(grid.out);
  write_json(grid.out / ("sweep-" + grid.name + ".json"), grid.meta);

  SweepRunResult result;
  result.runs.resize(grid.runs.size());
  std::vector<size_t> pending;
  for (size_t i = 0; i < grid.runs.size(); ++i) {
    const RunSpec& r = grid.runs[i];
    RunReport& rep = result.runs[i];
    rep.name = r.name;
    if (run_finished(r.dir)) {
      // A finished folder counts only if it was made with the same arguments.
      const nlohmann::json prev = read_json_file_or_null(r.dir / "run.json");
      if (prev.is_object() && prev.contains("args") && prev["args"] != r.to_json()["args"]) {
        rep.outcome = RunOutcome::kConflict;
        rep.detail = fmt::format(
            "{} holds a finished run with other arguments (see its run.json); remove it or use "
            "another out folder",
            r.dir.string());
        ++result.failed;
        log(fmt::format("sweep: conflict: {}", rep.detail));
      } else {
        rep.outcome = RunOutcome::kSkipped;
        ++result.skipped;
      }
      continue;
    }
    pending.push_back(i);
  }
  const size_t total = grid.runs.size();
  log(fmt::format("sweep {}: {} runs, {} finished already, {} to run with {} worker{} in {}",
                  grid.name, total, result.skipped, pending.size(), o.jobs, o.jobs == 1 ? "" : "s",
                  grid.out.string()));

  struct Running {
    size_t index;
    Clock::time_point start;
  };
  std::map<pid_t, Running> running;
  size_t next = 0;
  std::vector<double> fresh_walls;  // of runs this sweep finished from scratch (for the ETA)
  const Clock::time_point t0 = Clock::now();
  Clock::time_point last_progress = t0;

  auto progress = [&] {
    const size_t left = pending.size() - next;
    std::vector<double> elapsed;
    for (const auto& [pid, run] : running) elapsed.push_back(seconds(Clock::now() - run.start));
    const double eta_s = sweep_eta_s(fresh_walls, elapsed, left, o.jobs);
    const std::string eta = eta_s >= 0         ? format_duration(eta_s)
                            : result.done == 0 ? "unknown until a run finishes"
                                               : "unknown until a run started afresh finishes";
    log(fmt::format(
        "sweep {}: {}/{} finished ({} skipped, {} failed), {} running, {} queued; "
        "elapsed {}, ETA {}",
        grid.name, result.skipped + result.done + result.failed, total, result.skipped,
        result.failed, running.size(), left, format_duration(seconds(Clock::now() - t0)), eta));
    last_progress = Clock::now();
  };

  while (next < pending.size() || !running.empty()) {
    while (next < pending.size() && static_cast<int>(running.size()) < o.jobs) {
      const size_t i = pending[next++];
      const RunSpec& r = grid.runs[i];
      RunReport& rep = result.runs[i];
      if (fs::exists(r.dir / "run.json")) {
        // An unfinished run (killed or failed): `gairl run --resume` (in every run's arguments)
        // keeps the agents it finished and trains the others.
        rep.resumed = true;
        log(fmt::format("sweep: {} was unfinished ({}); resuming it", r.name, run_progress(r.dir)));
      }
      fs::create_directories(r.dir);
      write_json(r.dir / "run.json", r.to_json());
      std::vector<std::string> argv = program;
      for (const std::string& a : r.args()) argv.push_back(a);
      const pid_t pid = spawn(argv, r.dir / "run.log");
      running[pid] = {i, Clock::now()};
      log(fmt::format("sweep: started {} (pid {})", r.name, pid));
    }
    bool changed = false;
    for (auto it = running.begin(); it != running.end();) {
      int status = 0;
      const pid_t got = ::waitpid(it->first, &status, WNOHANG);
      if (got == 0) {
        ++it;
        continue;
      }
      const RunSpec& r = grid.runs[it->second.index];
      RunReport& rep = result.runs[it->second.index];
      rep.wall_s = seconds(Clock::now() - it->second.start);
      const bool ok = got > 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
      if (ok && run_finished(r.dir)) {
        rep.outcome = RunOutcome::kDone;
        ++result.done;
        if (!rep.resumed) fresh_walls.push_back(rep.wall_s);
        log(fmt::format("sweep: finished {} in {}", r.name, format_duration(rep.wall_s)));
      } else {
        rep.outcome = RunOutcome::kFailed;
        rep.detail = got < 0 ? "lost (waitpid failed)"
                     : ok    ? "exit 0 without a complete summary.json"
                             : describe_status(status);
        ++result.failed;
        const std::string last = last_line(r.dir / "run.log");
        log(fmt::format("sweep: FAILED {} ({}); log {}{}", r.name, rep.detail,
                        (r.dir / "run.log").string(), last.empty() ? "" : ": " + last));
      }
      it = running.erase(it);
      changed = true;
    }
    if (changed || seconds(Clock::now() - last_progress) >= o.progress_every_s) progress();
    if (!running.empty()) std::this_thread::sleep_for(std::chrono::duration<double>(o.poll_s));
  }
  if (pending.empty()) progress();
  return result;
}

}  // namespace gairl
