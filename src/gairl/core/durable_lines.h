// An append-only JSON Lines file whose every append is on disk (fdatasync) before it returns,
// and its torn-tail tolerant reader: the store of `gairl study` (server/study_store.h), and the
// two POSIX helpers the feedback log (feedback/feedback_log.cc) shares with it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace gairl {

// Writes all of `data` to `fd` (write() may write less than asked, or be interrupted); false on
// an error (errno tells which).
bool write_all_fd(int fd, std::string_view data);
// fsync of a folder, which makes a newly linked name in it durable; IoError naming it.
void sync_folder(const std::filesystem::path& dir);
// A new file holding `first`, written to a temporary file beside it, fsync'ed, linked into
// place and the folder synced (so `path` never exists without `first`); missing folders are
// created. Returns a descriptor open for appending. IoError "<path>: <what> exists already …"
// when it exists, or naming the reason it cannot be created.
int create_durable_file(const std::filesystem::path& path, std::string_view first,
                        const std::string& what);
// An existing file opened for appending; with `cut`, first cut (durably) to `good_bytes`, the
// end of its last complete line. IoError naming the file.
int reopen_durable_file(const std::filesystem::path& path, int64_t good_bytes, bool cut);
// Writes `text` to `fd` and fdatasyncs it. On failure `failed` is set, the file is cut back to
// `acknowledged` bytes and IoError names `path`; once `failed`, every call throws.
void durable_append(int fd, std::string_view text, int64_t acknowledged, bool& failed,
                    const std::filesystem::path& path);

struct LoadedLines {
  std::vector<nlohmann::json> lines;  // every complete line, the header first
  bool torn_tail = false;             // the last line had no newline or was not JSON: left out
  std::string warning;                // names the file, the line and why; "" when clean
  int64_t good_bytes = 0;             // length up to the end of the last complete line
};

// Reads a JSON Lines file. A torn last line (a writer killed mid-append, never acknowledged) is
// left out and reported in `warning`; a line before the last that is not a JSON object is an
// IoError naming the file and line, as is a file that cannot be read.
LoadedLines load_json_lines(const std::filesystem::path& path);

class DurableLines {
 public:
  // A new file holding `header` as its first line, written to a temporary file, synced and
  // linked into place (the path never exists without its header). IoError when it exists.
  static std::unique_ptr<DurableLines> create(const std::filesystem::path& path,
                                              const nlohmann::json& header);
  // An existing file to append to: a torn last line is cut off first (durably); what was read,
  // warning included, goes to `loaded`.
  static std::unique_ptr<DurableLines> reopen(const std::filesystem::path& path,
                                              LoadedLines& loaded);
  DurableLines(const DurableLines&) = delete;
  DurableLines& operator=(const DurableLines&) = delete;
  ~DurableLines();

  // One line, written and fdatasync'ed before it returns. IoError when writing fails: the file
  // is cut back to its last acknowledged line and refuses further appends. Thread-safe.
  void append(const nlohmann::json& record);
  const std::filesystem::path& path() const { return path_; }

 private:
  DurableLines(std::filesystem::path path, int fd, int64_t bytes);
  std::filesystem::path path_;
  int fd_ = -1;
  std::mutex mu_;
  int64_t bytes_ = 0;
  bool failed_ = false;
};

}  // namespace gairl
