// libFuzzer target: the feedback-log reader (feedback/feedback_log.h). The input is a log file's
// bytes (event lines, press records, control records). Only gairl::Error may escape
// load_feedback_log; a log that loaded must hold only valid events, and writing its header and
// events out again as the writer does (press records) must load to the same events.
#include <string>

#include "fuzz_util.h"
#include "gairl/core/error.h"
#include "gairl/feedback/feedback_log.h"
#include "gairl/feedback/feedback_record.h"

namespace {

bool fuzz_same_event(const gairl::FeedbackEvent& a, const gairl::FeedbackEvent& b) {
  return gairl::to_json(a) == gairl::to_json(b);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes = gairl::fuzz::as_text(data, size);
  const std::filesystem::path file = gairl::fuzz::scratch_file("feedback.jsonl", bytes);
  gairl::LoadedFeedbackLog log;
  try {
    log = gairl::load_feedback_log(file);
  } catch (const gairl::Error&) {
    return 0;
  }
  gairl::fuzz::check(log.good_bytes >= 0 && static_cast<size_t>(log.good_bytes) <= size,
                     "good_bytes lies outside the file");
  gairl::fuzz::check(log.torn_tail == !log.warning.empty(), "torn tail without a warning");
  gairl::fuzz::check(log.header.scale >= 1, "a header with scale < 1 loaded");
  std::string text = gairl::to_json(log.header).dump() + "\n";
  for (const gairl::FeedbackEvent& e : log.events)
    gairl::check_feedback_value(e.value, log.header.scale, "fuzz");  // throws: a finding
  text += gairl::feedback_records_text(log.events);
  const gairl::LoadedFeedbackLog again =
      gairl::load_feedback_log(gairl::fuzz::scratch_file("written.jsonl", text));
  gairl::fuzz::check(again.events.size() == log.events.size() && !again.torn_tail,
                     "a written log does not load to the same events");
  for (size_t i = 0; i < log.events.size(); ++i)
    gairl::fuzz::check(fuzz_same_event(again.events[i], log.events[i]),
                       "an event changed in a write and load");
  return 0;
}
