// DurableLines: POSIX writes with fdatasync per append, atomic creation, torn-tail tolerant load.
#include "gairl/core/durable_lines.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"

namespace gairl {

namespace fs = std::filesystem;

bool write_all_fd(int fd, std::string_view data) {
  size_t done = 0;
  while (done < data.size()) {
    ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += static_cast<size_t>(n);
  }
  return true;
}

void sync_folder(const fs::path& dir) {
  int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0)
    throw IoError(
        fmt::format("{}: cannot open folder to sync: {}", dir.string(), std::strerror(errno)));
  int rc = ::fsync(dfd);
  int err = errno;
  ::close(dfd);
  if (rc != 0)
    throw IoError(fmt::format("{}: fsync of folder failed: {}", dir.string(), std::strerror(err)));
}

int create_durable_file(const fs::path& path, std::string_view first, const std::string& what) {
  std::error_code ec;
  if (fs::exists(path, ec))
    throw IoError(
        fmt::format("{}: {} exists already; it is never overwritten", path.string(), what));
  const fs::path dir = path.parent_path();
  if (!dir.empty()) {
    fs::create_directories(dir, ec);
    if (ec) throw IoError(fmt::format("{}: cannot create folder: {}", dir.string(), ec.message()));
  }
  fs::path tmp = path;
  tmp += fmt::format(".tmp-{}", ::getpid());
  int tfd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (tfd < 0)
    throw IoError(fmt::format("{}: cannot create: {}", tmp.string(), std::strerror(errno)));
  bool ok = write_all_fd(tfd, first) && ::fsync(tfd) == 0;
  int err = errno;
  ::close(tfd);
  // link() fails if `path` appeared meanwhile, so a concurrent writer's file is never replaced.
  if (ok && ::link(tmp.c_str(), path.c_str()) != 0) {
    ok = false;
    err = errno;
  }
  ::unlink(tmp.c_str());
  if (!ok)
    throw IoError(fmt::format("{}: cannot create {}: {}", path.string(), what, std::strerror(err)));
  sync_folder(dir);
  int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0)
    throw IoError(
        fmt::format("{}: cannot open for append: {}", path.string(), std::strerror(errno)));
  return fd;
}

int reopen_durable_file(const fs::path& path, int64_t good_bytes, bool cut) {
  int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0)
    throw IoError(
        fmt::format("{}: cannot open for append: {}", path.string(), std::strerror(errno)));
  if (cut && (::ftruncate(fd, good_bytes) != 0 || ::fsync(fd) != 0)) {
    int err = errno;
    ::close(fd);
    throw IoError(fmt::format("{}: cannot cut off the torn last line: {}", path.string(),
                              std::strerror(err)));
  }
  return fd;
}

void durable_append(int fd, std::string_view text, int64_t acknowledged, bool& failed,
                    const fs::path& path) {
  if (failed)
    throw IoError(fmt::format("{}: an earlier write failed; the file accepts no more records",
                              path.string()));
  // fdatasync flushes the data and the file length, which is all a reader needs.
  if (!write_all_fd(fd, text) || ::fdatasync(fd) != 0) {
    int err = errno;
    failed = true;
    // Best effort: remove what this append may have left, so the file ends at an acknowledged
    // line; a reader would in any case report a partial line as a torn tail.
    if (::ftruncate(fd, acknowledged) == 0) ::fdatasync(fd);
    throw IoError(fmt::format("{}: write failed: {}", path.string(), std::strerror(err)));
  }
}

LoadedLines load_json_lines(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(fmt::format("{}: cannot be read", path.string()));
  LoadedLines out;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    // Only the last line can end without a newline: the append writing it never returned.
    const bool complete = !in.eof();
    const bool last = !complete || in.peek() == std::char_traits<char>::eof();
    nlohmann::json j;
    try {
      j = parse_json_text(line);
    } catch (const nlohmann::json::exception&) {
      j = nlohmann::json(nlohmann::json::value_t::discarded);
    }
    if (!complete || !j.is_object()) {
      if (last) {
        out.torn_tail = true;
        out.warning = fmt::format("{}:{}: torn last line ({}); left out, it was never acknowledged",
                                  path.string(), line_no,
                                  complete ? "not a JSON object" : "no newline at its end");
        break;
      }
      throw IoError(fmt::format("{}:{}: not a JSON object", path.string(), line_no));
    }
    out.lines.push_back(std::move(j));
    out.good_bytes += static_cast<int64_t>(line.size()) + 1;
  }
  return out;
}

DurableLines::DurableLines(fs::path path, int fd, int64_t bytes)
    : path_(std::move(path)), fd_(fd), bytes_(bytes) {}

DurableLines::~DurableLines() {
  if (fd_ >= 0) ::close(fd_);
}

std::unique_ptr<DurableLines> DurableLines::create(const fs::path& path,
                                                   const nlohmann::json& header) {
  const std::string text = header.dump() + "\n";
  const int fd = create_durable_file(path, text, "file");
  return std::unique_ptr<DurableLines>(
      new DurableLines(path, fd, static_cast<int64_t>(text.size())));
}

std::unique_ptr<DurableLines> DurableLines::reopen(const fs::path& path, LoadedLines& loaded) {
  loaded = load_json_lines(path);
  const int fd = reopen_durable_file(path, loaded.good_bytes, loaded.torn_tail);
  return std::unique_ptr<DurableLines>(new DurableLines(path, fd, loaded.good_bytes));
}

void DurableLines::append(const nlohmann::json& record) {
  const std::string text =
      record.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  std::lock_guard lk(mu_);
  durable_append(fd_, text, bytes_, failed_, path_);
  bytes_ += static_cast<int64_t>(text.size());
}

}  // namespace gairl
