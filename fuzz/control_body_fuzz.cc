// libFuzzer target: the body of POST /api/control (LiveSession::control). An accepted speed
// request must leave the frame rate within [1, max_fps].
#include "live_session_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static gairl::fuzz::FuzzLiveSession s(gairl::CreditMode::kShown);
  const std::optional<nlohmann::json> body = gairl::fuzz::parse_body(data, size);
  if (!body) return 0;
  gairl::fuzz::answer([&] {
    nlohmann::json reply = s.session.control(*body);
    const double fps = reply["state"]["fps"].get<double>();
    gairl::fuzz::check(fps >= 1 && fps <= reply["state"]["max_fps"].get<double>(),
                       "fps out of range");
    return reply;
  });
  return 0;
}
