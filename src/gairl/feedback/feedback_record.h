// The lines of a feedback log after its header (feedback_log.h). Three kinds:
//   - a press record (version 2): one key press with every step it was credited to, the steps
//     as runs of consecutive step indices with one weight each, so a Deep TAMER press at 60 fps
//     (~228 credited steps) is one line of a few kB instead of ~228 lines of ~230 bytes;
//   - an event line (version 1's only kind): one FeedbackEvent, still written for an event that
//     belongs to no press (press -1);
//   - a control record: what the session did (a speed change, a pause, a resume), no feedback;
//     every reader of events skips it.
// A loaded log expands press records back into the events they hold, bit for bit.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gairl/feedback/feedback_event.h"

namespace gairl {

// The lines ("…\n" each) that hold `events`, in order: a run of consecutive events of one press
// (press >= 0, the same run, value, source, times and received_at) is one press record; any
// other event is an event line.
std::string feedback_records_text(const std::vector<FeedbackEvent>& events);

// One press record for `events`, which must all share the press fields above (InvalidState
// otherwise).
nlohmann::json press_record_json(const std::vector<FeedbackEvent>& events);

// True when `line` is a control record ({"control": "<name>", …}).
bool is_control_record(const nlohmann::json& line);

// The events one non-header line holds, appended to `out` (none for a control record). Throws
// IoError naming `where` (file:line) and the field for a malformed line.
void feedback_line_events(const nlohmann::json& line, const std::string& where,
                          std::vector<FeedbackEvent>& out);

}  // namespace gairl
