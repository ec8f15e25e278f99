// libFuzzer target: the body of POST /api/feedback (LiveSession::feedback and
// WebFeedbackSource::press), in a session crediting the shown frame and one using Deep TAMER.
// An acknowledged press must be counted and credited to shown steps with weights in (0, 1].
#include "live_session_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using gairl::fuzz::FuzzLiveSession;
  static FuzzLiveSession shown(gairl::CreditMode::kShown);
  static FuzzLiveSession tamer(gairl::CreditMode::kDeepTamer);
  const std::optional<nlohmann::json> body = gairl::fuzz::parse_body(data, size);
  if (!body) return 0;
  for (FuzzLiveSession* s : {&shown, &tamer}) {
    const int64_t before = s->source->stats().presses;
    gairl::fuzz::answer([&] {
      nlohmann::json reply = s->session.feedback(*body);
      gairl::fuzz::check(s->source->stats().presses == before + 1, "a press was not counted");
      gairl::fuzz::check(!reply["credited"].empty(), "a press credited to no step");
      for (const auto& w : reply["credited"])
        gairl::fuzz::check(w["weight"].get<double>() > 0 && w["weight"].get<double>() <= 1,
                           "a credit weight outside (0, 1]");
      return reply;
    });
  }
  return 0;
}
