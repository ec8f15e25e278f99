// The routes of `gairl study` (docs/study.md "HTTP"): the study page's files, a participant's
// arrival (no token: it hands one out), their own state and actions behind their capability
// token, and the experimenter's dashboard and download behind the admin token. A route acts
// only on the participant whose token the request carries, so no request can name — let alone
// read or change — another participant. Served by HttpServer's transport within the same
// bounds as `gairl serve` (http_config.h). A participant's live step (study_sessions.h) is
// reached under /api/live/ and its page under /live/; its event stream is the session's own.
#pragma once

#include <atomic>
#include <map>
#include <string>
#include <utility>

#include "gairl/server/http_api.h"
#include "gairl/server/study_sessions.h"
#include "gairl/server/study_store.h"

namespace gairl {

class StudyApi : public HttpRoutesWithoutStream {
 public:
  // config.token is the admin token; the page's files come from config.web_dir (IoError naming a
  // missing one). `sessions` (optional) runs the live steps; without it /api/live/ answers 404.
  StudyApi(StudyStore& store, const HttpServerConfig& config, StudySessions* sessions = nullptr);
  HttpReply handle(const HttpRequestView& request) const override;
  void set_port(int port) override;

  // GET /api/me's body for a participant.
  nlohmann::json participant_json(const StudyParticipant& p) const;
  // GET /api/admin/dashboard's body.
  nlohmann::json dashboard_json() const;

 private:
  HttpReply route(const HttpRequestView& r, std::string_view path, std::string_view query) const;
  HttpReply participant_route(const HttpRequestView& r, std::string_view path,
                              const std::string& token) const;
  HttpReply admin_route(std::string_view path) const;
  HttpReply live_route(const HttpRequestView& r, std::string_view path, const StudyParticipant& me,
                       const std::string& token) const;

  StudyStore& store_;
  StudySessions* sessions_;
  std::string admin_token_;
  HttpFiles files_;
  std::atomic<int> port_{-1};
};

}  // namespace gairl
