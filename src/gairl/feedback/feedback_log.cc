// FeedbackLog: POSIX writes with fdatasync per append, atomic creation, torn-tail tolerant load.
#include "gairl/feedback/feedback_log.h"

#include <fcntl.h>
#include <fmt/chrono.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>

#include "gairl/core/durable_lines.h"
#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/feedback/feedback_record.h"

namespace gairl {

namespace fs = std::filesystem;

nlohmann::json to_json(const FeedbackLogHeader& h) {
  return nlohmann::json{{"format", kFeedbackLogFormat},
                        {"version", h.version},
                        {"run", h.run},
                        {"env", h.env},
                        {"scale", h.scale},
                        {"created", h.created},
                        {"meta", h.meta}};
}

FeedbackLogHeader feedback_log_header_from_json(const nlohmann::json& j, const std::string& where) {
  // (value("format", "") would throw nlohmann's type_error for a "format" that is no string.)
  if (!j.is_object() || !j.contains("format") || j["format"] != kFeedbackLogFormat)
    throw IoError(
        fmt::format("{}: not a gairl feedback log (the first line must be a header "
                    "with \"format\": \"{}\")",
                    where, kFeedbackLogFormat));
  FeedbackLogHeader h;
  auto get = [&](const char* key, auto& out, auto check, const char* expected) {
    auto it = j.find(key);
    if (it == j.end() || !check(*it))
      throw IoError(fmt::format("{}: header field '{}' must be {} (got {})", where, key, expected,
                                it == j.end() ? "nothing" : json_excerpt(*it)));
    out = it->template get<std::decay_t<decltype(out)>>();
  };
  get(
      "version", h.version, [](const auto& v) { return v.is_number_integer(); }, "an integer");
  if (h.version < 1 || h.version > kFeedbackLogVersion)
    throw IoError(fmt::format(
        "{}: feedback log version {} is not supported (this build reads versions 1 to {})", where,
        h.version, kFeedbackLogVersion));
  auto is_str = [](const auto& v) { return v.is_string(); };
  get("run", h.run, is_str, "a string");
  get("env", h.env, is_str, "a string");
  get("created", h.created, is_str, "a string");
  get(
      "scale", h.scale,
      [](const auto& v) { return v.is_number_integer() && v.template get<int>() >= 1; },
      "an integer >= 1");
  get(
      "meta", h.meta, [](const auto& v) { return v.is_object(); }, "an object");
  return h;
}

namespace {

std::string utc_now() {
  return fmt::format(
      "{:%Y-%m-%dT%H:%M:%SZ}",
      fmt::gmtime(std::chrono::system_clock::to_time_t(std::chrono::system_clock::now())));
}

void check_event(const FeedbackEvent& e, int scale) {
  check_feedback_value(e.value, scale, fmt::format("feedback event (press {})", e.press));
  if (!std::isfinite(e.time_given) || !std::isfinite(e.time_received))
    throw ConfigError(fmt::format("feedback event (press {}): times must be finite (got {}, {})",
                                  e.press, e.time_given, e.time_received));
  if (!(e.weight > 0 && e.weight <= 1))
    throw ConfigError(fmt::format("feedback event (press {}): weight must be in (0, 1] (got {})",
                                  e.press, e.weight));
  if (e.episode < 0 || e.step < 0)
    throw ConfigError(
        fmt::format("feedback event (press {}): episode and step must be >= 0 "
                    "(got {}, {})",
                    e.press, e.episode, e.step));
}

}  // namespace

LoadedFeedbackLog load_feedback_log(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(fmt::format("{}: cannot open feedback log", path.string()));
  LoadedFeedbackLog out;
  std::string line;
  int64_t offset = 0;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    // getline stops at end of file without a newline only on the last line: that line was being
    // written when the writer stopped, and its append never returned.
    bool complete = !in.eof();
    bool last = !complete || in.peek() == std::char_traits<char>::eof();
    std::string where = fmt::format("{}:{}", path.string(), line_no);
    nlohmann::json j;
    try {
      j = parse_json_text(line);
    } catch (const nlohmann::json::exception&) {
      j = nlohmann::json(nlohmann::json::value_t::discarded);
    }
    bool torn = !complete || j.is_discarded();
    if (torn && last && line_no > 1) {
      out.torn_tail = true;
      out.warning = fmt::format(
          "{}: last line is incomplete ({}; {} bytes) and was left out: the writer stopped in the "
          "middle of an append that was never acknowledged",
          where, complete ? "not valid JSON" : "no trailing newline", line.size());
      break;
    }
    if (j.is_discarded())
      throw IoError(
          fmt::format("{}: line is not valid JSON (a feedback log is corrupt only if "
                      "something other than its writer changed it)",
                      where));
    if (!complete) throw IoError(fmt::format("{}: header line is incomplete", where));
    if (line_no == 1) {
      out.header = feedback_log_header_from_json(j, where);
    } else {
      const size_t first = out.events.size();
      feedback_line_events(j, where, out.events);
      out.event_lines.resize(out.events.size(), line_no);
      if (is_control_record(j)) out.controls.push_back(std::move(j));
      try {
        for (size_t k = first; k < out.events.size(); ++k)
          check_feedback_value(out.events[k].value, out.header.scale, where);
      } catch (const ConfigError& err) {
        throw IoError(err.what());
      }
    }
    offset += static_cast<int64_t>(line.size()) + 1;
  }
  if (line_no == 0)
    throw IoError(fmt::format("{}: feedback log is empty (no header)", path.string()));
  out.good_bytes = offset;
  return out;
}

FeedbackLog::FeedbackLog(fs::path path, FeedbackLogHeader header, int fd, int64_t bytes,
                         int64_t events)
    : path_(std::move(path)), header_(std::move(header)), fd_(fd), bytes_(bytes), events_(events) {}

FeedbackLog::~FeedbackLog() {
  if (fd_ >= 0) ::close(fd_);
}

std::unique_ptr<FeedbackLog> FeedbackLog::create(const fs::path& path, FeedbackLogHeader header) {
  if (header.scale < 1)
    throw ConfigError(fmt::format("{}: feedback log header scale must be >= 1 (got {})",
                                  path.string(), header.scale));
  header.version = kFeedbackLogVersion;
  if (header.created.empty()) header.created = utc_now();
  const std::string text = to_json(header).dump() + "\n";
  const int fd = create_durable_file(path, text, "feedback log");
  return std::unique_ptr<FeedbackLog>(
      new FeedbackLog(path, std::move(header), fd, static_cast<int64_t>(text.size()), 0));
}

std::unique_ptr<FeedbackLog> FeedbackLog::reopen(const fs::path& path, LoadedFeedbackLog* loaded) {
  LoadedFeedbackLog log = load_feedback_log(path);
  const int fd = reopen_durable_file(path, log.good_bytes, log.torn_tail);
  auto out = std::unique_ptr<FeedbackLog>(new FeedbackLog(path, log.header, fd, log.good_bytes,
                                                          static_cast<int64_t>(log.events.size())));
  if (loaded) *loaded = std::move(log);
  return out;
}

void FeedbackLog::append(const FeedbackEvent& event) { append(std::vector<FeedbackEvent>{event}); }

void FeedbackLog::expect_again(std::vector<FeedbackEvent> events) {
  std::lock_guard<std::mutex> lock(mu_);
  again_ = std::move(events);
  again_seen_ = 0;
}

void FeedbackLog::append(const std::vector<FeedbackEvent>& events) {
  if (events.empty()) return;
  std::string text;
  for (const auto& e : events) check_event(e, header_.scale);
  std::lock_guard<std::mutex> lock(mu_);
  size_t i = 0;  // events[i…] are new
  for (; i < events.size() && again_seen_ < again_.size(); ++i, ++again_seen_)
    if (!(events[i] == again_[again_seen_]))
      throw InvalidState(fmt::format(
          "{}: event {} of the log: the run computed again gave another event here ({} instead of "
          "{}): the program, its data or the settings changed since the log was written",
          path_.string(), again_seen_ + 1, to_json(events[i]).dump(),
          to_json(again_[again_seen_]).dump()));
  const size_t first_new = i;
  if (header_.version >= 2) {
    text = feedback_records_text(std::vector<FeedbackEvent>(events.begin() + i, events.end()));
  } else {  // a version-1 log reopened: its own form, one event a line
    for (; i < events.size(); ++i) text += to_json(events[i]).dump() + "\n";
  }
  if (text.empty()) return;
  write_locked(text);
  events_ += static_cast<int64_t>(events.size() - first_new);
}

bool FeedbackLog::append_control(const nlohmann::json& record) {
  if (!is_control_record(record) || !record["control"].is_string() ||
      record["control"].get<std::string>().empty())
    throw InvalidState(
        fmt::format("{}: a control record needs a non-empty string 'control' (got {})",
                    path_.string(), json_excerpt(record)));
  if (header_.version < 2) return false;
  const std::string text =
      record.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  std::lock_guard<std::mutex> lock(mu_);
  write_locked(text);
  return true;
}

void FeedbackLog::write_locked(const std::string& text) {
  durable_append(fd_, text, bytes_, failed_, path_);
  bytes_ += static_cast<int64_t>(text.size());
}

int64_t FeedbackLog::events() const {
  std::lock_guard<std::mutex> lock(mu_);
  return events_;
}

}  // namespace gairl
