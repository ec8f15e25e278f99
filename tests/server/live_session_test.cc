// Tests for server/live_session.h: the request bodies the HTTP layer hands to the session.
#include "gairl/server/live_session.h"

#include <gtest/gtest.h>

#include <string>

#include "gairl/core/error.h"

namespace gairl {
namespace {

std::string config_error_of(LiveSession& s, const nlohmann::json& body, bool feedback) {
  try {
    feedback ? s.feedback(body) : s.control(body);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no ConfigError)";
}

// Found by fuzz/feedback_body_fuzz.cc: a value nested 100,000 deep was written into the 400's
// message recursively and overflowed the stack (the session died). The message now quotes the
// start of the value.
TEST(LiveSessionBodies, DeepValuesAreRefusedWithAShortMessage) {
  LiveSessionConfig c;
  c.env = "CartPole-v1";
  LiveSession s(c);
  const int n = 100000;
  const nlohmann::json body =
      nlohmann::json::parse(R"({"value": )" + std::string(n, '[') + std::string(n, ']') +
                            R"(, "step_id": 0, "client_time": 1})");
  const std::string e = config_error_of(s, body, true);
  EXPECT_EQ(e.rfind("POST /api/feedback: 'value' must be a number (got [[[[", 0), 0u) << e;
  EXPECT_LT(e.size(), 200u);
  const nlohmann::json speed = {{"action", "speed"}, {"fps", 1e308}};
  EXPECT_EQ(config_error_of(s, speed, false),
            "POST /api/control: fps must be in [1, 60] (got 1e+308)");
}

}  // namespace
}  // namespace gairl
