// The durable feedback log: one JSON object per line (JSON Lines), a header line first, every
// append written and fsync'ed before it returns, and a loader that survives a writer killed
// mid-line.
//
// Why JSON Lines and not SQLite: no extra dependency (nlohmann-json is already linked); the log is
// append-only, which is exactly what a line file does well; `grep`, `jq` and pandas read it
// directly; and the only torn state a crash can leave is a last line without its newline, which
// the loader detects in a few lines of code. SQLite would add a library, a schema and a WAL whose
// durability depends on its PRAGMA settings, for no query we need.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gairl/feedback/feedback_event.h"

namespace gairl {

// Version 2 writes a key press as one press record (feedback_record.h) and may hold control
// records; version 1 (one event a line) is still read, and a reopened version-1 log is appended
// to in its own form.
inline constexpr int kFeedbackLogVersion = 2;
inline constexpr const char* kFeedbackLogFormat = "gairl-feedback-log";

// The first line of a log.
struct FeedbackLogHeader {
  std::string run;  // run id
  std::string env;  // environment id, e.g. "CartPole-v1"
  int scale = 0;    // N of R_h: every event's value must be +N, +1, -1 or -N (feedback_scale(env))
  nlohmann::json meta = nlohmann::json::object();  // free-form run metadata (seed, config, …)
  int version = kFeedbackLogVersion;               // format version, written by the writer
  std::string created;  // UTC creation time, ISO 8601; the writer fills it in
};

nlohmann::json to_json(const FeedbackLogHeader& h);
// Throws IoError naming `where` and the field when the line is not a gairl feedback-log header
// of a version this build reads.
FeedbackLogHeader feedback_log_header_from_json(const nlohmann::json& j, const std::string& where);

struct LoadedFeedbackLog {
  FeedbackLogHeader header;
  std::vector<FeedbackEvent> events;     // every event of the complete lines, in file order (a
                                         // press record gives one per credited step)
  std::vector<int> event_lines;          // the line (1-based; the header is 1) of each event
  std::vector<nlohmann::json> controls;  // the control records, in file order (no feedback)
  bool torn_tail = false;                // the last line was incomplete and was left out
  std::string warning;                   // names the file, the line and why; empty if clean
  int64_t good_bytes = 0;                // file length up to the end of the last complete line
};

// Reads a log. A torn last line (no trailing newline, or not JSON) is what a writer killed
// mid-append leaves; it was never acknowledged, so it is dropped and reported in `warning`, not
// fatal. Anything else that is wrong — a missing or foreign header, a malformed line before the
// last, an event whose value is not one of ±N, ±1 — throws IoError naming the file and line.
LoadedFeedbackLog load_feedback_log(const std::filesystem::path& path);

class FeedbackLog {
 public:
  // Creates the log with only its header line. The header is written to a temporary file,
  // fsync'ed and then linked into place, so `path` never exists without a complete header.
  // Creates missing parent folders. Throws IoError if `path` exists (a log is never overwritten)
  // or cannot be written; ConfigError if header.scale < 1.
  static std::unique_ptr<FeedbackLog> create(const std::filesystem::path& path,
                                             FeedbackLogHeader header);
  // Opens an existing log to append to it (e.g. a server restarted after a crash). A torn last
  // line is cut off first (and durably); the load result, warning included, goes to `loaded`.
  static std::unique_ptr<FeedbackLog> reopen(const std::filesystem::path& path,
                                             LoadedFeedbackLog* loaded = nullptr);

  FeedbackLog(const FeedbackLog&) = delete;
  FeedbackLog& operator=(const FeedbackLog&) = delete;
  ~FeedbackLog();

  // Returns only after the line is written and fdatasync'ed: an acknowledged event survives a
  // crash or SIGKILL of this process (and a power loss, as far as the disk honours the flush).
  // Throws ConfigError for an invalid value (not ±N, ±1), a non-finite time or a weight outside
  // (0, 1] — nothing is written then; IoError if writing fails (the log is then cut back to its
  // last acknowledged line and refuses further appends, because after a failed fsync the state
  // of the page cache is unknown). Thread-safe.
  void append(const FeedbackEvent& event);
  // Several events (e.g. the credit-assignment split of one key press) with one write and one
  // fsync; all are acknowledged together when it returns.
  // The new events are written as press records (one line per press, feedback_record.h).
  void append(const std::vector<FeedbackEvent>& events);
  // A control record ({"control": "speed" | "pause" | "resume", …}: what the session did; it
  // holds no feedback and readers of events skip it), written and fdatasync'ed like an event.
  // Returns false, writing nothing, for a reopened version-1 log (its readers know no control
  // records). InvalidState for a record without a non-empty string "control"; IoError as above.
  bool append_control(const nlohmann::json& record);

  // A run computed again from the start (`gairl serve --resume`) gives the events the log holds
  // once more: the next appends are checked against `events` (the log's own, in order) and not
  // written a second time; InvalidState naming the file and the event (1-based) at the first that
  // differs. Appends after the last of them are written as usual.
  void expect_again(std::vector<FeedbackEvent> events);

  int64_t events() const;  // events in the log, including those there before reopen()
  const FeedbackLogHeader& header() const { return header_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  FeedbackLog(std::filesystem::path path, FeedbackLogHeader header, int fd, int64_t bytes,
              int64_t events);
  void write_locked(const std::string& text);  // mu_ held: write, fdatasync, or fail for good

  std::filesystem::path path_;
  FeedbackLogHeader header_;
  int fd_ = -1;
  mutable std::mutex mu_;
  int64_t bytes_ = 0;   // file length after the last acknowledged append
  int64_t events_ = 0;  // events acknowledged
  bool failed_ = false;
  std::vector<FeedbackEvent> again_;  // expect_again's events
  size_t again_seen_ = 0;             // of which given again so far
};

}  // namespace gairl
