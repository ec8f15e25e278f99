// Shared by the request-body targets: a live training session of CartPole-v1 whose page has shown
// ten frames, as the HTTP layer hands it a parsed POST body. The body is parsed as the HTTP layer
// does (text that is not JSON is its 400, not the session's concern); the session may answer only
// with ConfigError (400) or InvalidState (409): anything else would be a 500 or a crash.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "fuzz_util.h"
#include "gairl/core/error.h"
#include "gairl/server/live_session.h"

namespace gairl::fuzz {

struct FuzzLiveSession {
  LiveSession session;
  std::shared_ptr<WebFeedbackSource> source;

  explicit FuzzLiveSession(CreditMode mode) : session(config()) {
    FeedbackLogHeader h;
    h.run = "fuzz";
    h.env = "CartPole-v1";
    h.scale = feedback_scale(h.env);
    CreditConfig c;
    c.mode = mode;
    const std::string log = "feedback-web-" + to_string(mode) + ".jsonl";
    source = std::make_shared<WebFeedbackSource>("fuzz", h.env, c,
                                                 FeedbackLog::create(scratch_dir() / log, h));
    session.begin_run(source, scratch_dir().string());
    for (int k = 0; k < 10; ++k) source->shown(k, StepId{0, k}, session.now());
  }
  static LiveSessionConfig config() {
    LiveSessionConfig c;
    c.env = "CartPole-v1";
    return c;
  }
};

// The body as JSON, or nothing when the HTTP layer would refuse it before the session sees it.
inline std::optional<nlohmann::json> parse_body(const uint8_t* data, size_t size) {
  try {
    return nlohmann::json::parse(as_text(data, size));
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

// Runs `route` on the body; a reply must say ok.
template <class F>
void answer(F&& route) {
  try {
    const nlohmann::json reply = route();
    check(reply.value("ok", false) == true, "a reply without \"ok\": true");
    (void)reply.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  } catch (const ConfigError&) {
  } catch (const InvalidState&) {
  }
}

}  // namespace gairl::fuzz
