// Run folder files: summary.json, monitor.csv, progress.csv, and the progress line.
#include "gairl/rl/run_output.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "gairl/core/error.h"
#include "gairl/rl/tensor_file.h"
#include "gairl/rl/train_hooks.h"

namespace gairl {
namespace fs = std::filesystem;

double unix_time() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

fs::path default_run_dir(const std::string& env_id, const std::string& algo, uint64_t seed,
                         std::time_t when) {
  std::tm tm{};
  localtime_r(&when, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
  return fs::path("runs") / fmt::format("{}__{}__{}__{}", env_id, algo, seed, stamp);
}

void ensure_dir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(fmt::format("{}: cannot create folder ({})", dir.string(), ec.message()));
}

RunFolderLock::RunFolderLock(const fs::path& dir) : dir_(dir) {
  std::error_code ec;
  made_dir_ = !fs::exists(dir, ec);
  ensure_dir(dir);
  const fs::path file = dir / "run.lock";
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw IoError(fmt::format("{}: cannot be created ({})", file.string(), std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK)
      throw IoError(fmt::format(
          "{}: another gairl process is training this run folder ({} is locked); wait for it "
          "to end, or use another folder",
          dir.string(), file.string()));
    throw IoError(fmt::format("{}: cannot be locked ({})", file.string(), std::strerror(err)));
  }
}

RunFolderLock::~RunFolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the only descriptor releases the flock
}

void RunFolderLock::release_if_unused() {
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir_, ec))
    if (e.path().filename() != "run.lock") return;
  if (ec || fd_ < 0) return;
  fs::remove(dir_ / "run.lock", ec);  // while still held: no other process can take it meanwhile
  ::close(fd_);
  fd_ = -1;
  if (made_dir_) fs::remove(dir_, ec);  // only when empty
}

nlohmann::json RunSummary::to_json() const {
  nlohmann::json j = {
      {"algo", algo},       {"env", env},           {"seed", seed},     {"env_steps", env_steps},
      {"updates", updates}, {"episodes", episodes}, {"wall_s", wall_s}, {"eval", eval.to_json()},
      {"config", config}};
  for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
  return j;
}

void write_summary(const fs::path& dir, const RunSummary& s) {
  write_file_atomic(dir / "summary.json", s.to_json().dump(2) + "\n");
}

namespace {
uint64_t append(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::app);
  if (!out) throw IoError(fmt::format("{}: cannot open for appending", file.string()));
  out << text;
  out.flush();
  if (!out) throw IoError(fmt::format("{}: write failed", file.string()));
  return text.size();
}

std::string fixed6(double v) {
  // SB3 rounds r and t to 6 decimals; Python prints the shortest form of the rounded value.
  const double r = std::round(v * 1e6) / 1e6;
  std::string s = fmt::format("{}", r);
  if (std::isfinite(r) && s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}
}  // namespace

MonitorCsv::MonitorCsv(const fs::path& file, const std::string& env_id)
    : file_(file), t_start_(unix_time()) {
  const std::string head =
      fmt::format("#{}\nr,l,t\n", nlohmann::json{{"t_start", t_start_}, {"env_id", env_id}}.dump());
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError(fmt::format("{}: cannot open for writing", file.string()));
  out << head;
  if (!out) throw IoError(fmt::format("{}: write failed", file.string()));
  bytes_ = head.size();
}

MonitorCsv MonitorCsv::resume(const fs::path& file, uint64_t bytes, double t_start) {
  truncate_file(file, bytes, "start the run afresh in another folder");
  MonitorCsv m;
  m.file_ = file;
  m.t_start_ = t_start;
  m.bytes_ = bytes;
  return m;
}

void MonitorCsv::add(double episode_return, int64_t length) {
  bytes_ += append(file_, fmt::format("{},{},{}\n", fixed6(episode_return), length,
                                      fixed6(unix_time() - t_start_)));
}

ProgressCsv::ProgressCsv(const fs::path& file, std::vector<std::string> columns)
    : file_(file), columns_(std::move(columns)) {
  std::string head;
  for (size_t i = 0; i < columns_.size(); ++i) head += (i ? "," : "") + columns_[i];
  head += "\n";
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError(fmt::format("{}: cannot open for writing", file.string()));
  out << head;
  if (!out) throw IoError(fmt::format("{}: write failed", file.string()));
  bytes_ = head.size();
}

ProgressCsv ProgressCsv::resume(const fs::path& file, std::vector<std::string> columns,
                                uint64_t bytes) {
  truncate_file(file, bytes, "start the run afresh in another folder");
  ProgressCsv p;
  p.file_ = file;
  p.columns_ = std::move(columns);
  p.bytes_ = bytes;
  return p;
}

void ProgressCsv::add(const std::vector<double>& values) {
  if (values.size() != columns_.size())
    throw ShapeError(fmt::format("{}: row has {} values for {} columns", file_.string(),
                                 values.size(), columns_.size()));
  std::string row;
  for (size_t i = 0; i < values.size(); ++i) {
    if (i) row += ",";
    if (std::isfinite(values[i])) row += fmt::format("{}", values[i]);
  }
  bytes_ += append(file_, row + "\n");
}

ProgressLine::ProgressLine(bool enabled, double min_interval_s)
    : enabled_(enabled),
      tty_(::isatty(2) != 0),
      min_interval_(min_interval_s),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

double ProgressLine::steps_per_second(int64_t steps) const {
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  return s > 0 ? static_cast<double>(steps - start_steps_) / s : 0.0;
}

void ProgressLine::reset_rate(int64_t steps) {
  start_ = std::chrono::steady_clock::now();
  start_steps_ = steps;
}

void ProgressLine::update(int64_t steps, int64_t total, double recent_return,
                          const std::string& note, bool force) {
  notify_train_progress(steps, total);
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (!force && since < (tty_ ? min_interval_ : 10.0)) return;
  last_ = now;
  const double sps = steps_per_second(steps);
  std::string line =
      fmt::format("steps {}/{} ({:.0f}%)  {:.0f} steps/s", steps, total,
                  100.0 * static_cast<double>(steps) / static_cast<double>(total), sps);
  if (std::isfinite(recent_return)) line += fmt::format("  return {:.1f}", recent_return);
  if (sps > 0 && steps < total) {
    const auto eta = static_cast<int64_t>(static_cast<double>(total - steps) / sps);
    line += fmt::format("  ETA {}:{:02d}", eta / 60, eta % 60);
  }
  if (!note.empty()) line += "  " + note;
  if (tty_)
    std::fprintf(stderr, "\r%-100s", line.c_str());
  else
    std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressLine::finish() {
  if (enabled_ && drawn_ && tty_) std::fprintf(stderr, "\n");
  drawn_ = false;
}

}  // namespace gairl
