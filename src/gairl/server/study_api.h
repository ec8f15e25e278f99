// The routes of `gairl study` (docs/study.md "HTTP"): the study page's files, a participant's
// arrival (no token: it hands one out), their own state and actions behind their capability
// token, and the experimenter's dashboard and download behind the admin token. A route acts
// only on the participant whose token the request carries, so no request can name — let alone
// read or change — another participant. Served by HttpServer's transport within the same
// bounds as `gairl serve` (http_config.h); it has no event stream.
#pragma once

#include <atomic>
#include <map>
#include <string>
#include <utility>

#include "gairl/server/http_api.h"
#include "gairl/server/study_store.h"

namespace gairl {

class StudyApi : public HttpRoutes {
 public:
  // config.token is the admin token; the page's files come from config.web_dir (IoError naming a
  // missing one).
  StudyApi(StudyStore& store, const HttpServerConfig& config);
  HttpReply handle(const HttpRequestView& request) const override;
  void set_port(int port) override { port_ = port; }

  std::string stream_hello(int64_t&) const override { return ""; }
  std::string stream_news(int64_t&, bool& closed) const override {
    closed = true;
    return "";
  }
  bool add_watcher() const override { return false; }
  void remove_watcher() const override {}
  int watchers() const override { return 0; }
  bool streams_ending() const override { return true; }
  void set_message_hook(std::function<void()>) const override {}

  // GET /api/me's body for a participant.
  nlohmann::json participant_json(const StudyParticipant& p) const;
  // GET /api/admin/dashboard's body.
  nlohmann::json dashboard_json() const;

 private:
  HttpReply route(const HttpRequestView& r, std::string_view path, std::string_view query) const;
  HttpReply participant_route(const HttpRequestView& r, std::string_view path,
                              const std::string& token) const;
  HttpReply admin_route(std::string_view path) const;

  StudyStore& store_;
  std::string admin_token_;
  HttpFiles files_;
  std::atomic<int> port_{-1};
};

}  // namespace gairl
