// run_study: the study file, its store and its server (study.h).
#include "gairl/server/study.h"

#include <fmt/format.h>
#include <pthread.h>
#include <signal.h>

#include <cstdio>

#include "gairl/core/error.h"
#include "gairl/core/paths.h"
#include "gairl/server/http_server.h"
#include "gairl/server/study_api.h"

namespace gairl {

namespace fs = std::filesystem;

namespace {

std::string study_host(const std::string& bind) {
  const std::string host = (bind == "0.0.0.0" || bind == "::" || bind.empty()) ? "127.0.0.1" : bind;
  return host.find(':') != std::string::npos ? "[" + host + "]" : host;
}

// Blocks SIGINT and SIGTERM in every thread started after it, and waits for one.
void wait_for_stop_signal() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  int sig = 0;
  sigwait(&set, &sig);
  std::fprintf(stderr, "gairl study: %s, stopping (every acknowledged record is on disk)\n",
               sig == SIGINT ? "SIGINT" : "SIGTERM");
}

}  // namespace

void run_study(const StudyOptions& o) {
  if (o.port < 0 || o.port > 65535)
    throw ConfigError(fmt::format("--port must be in [0, 65535] (got {})", o.port));
  const StudyConfig study = load_study_config(o.study);
  const fs::path out =
      o.out.empty() ? fs::path("runs") / ("study__" + study.name) : fs::path(o.out);
  StudyStore store(study, out);
  if (!store.warning().empty()) std::fprintf(stderr, "gairl study: %s\n", store.warning().c_str());
  HttpServerConfig hc;
  hc.bind = o.bind;
  hc.port = o.port;
  hc.token = make_session_token();  // the admin token
  hc.web_dir = find_data("web/study.html").parent_path();
  hc.max_body = 64 << 10;  // a questionnaire's free-text answers
  // Signals are blocked before the server's threads start, so only the waiting thread takes them.
  if (o.handle_signals) {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
  }
  // Before the server (destroyed after it): the participants' live steps.
  StudySessions sessions(store, out, hc);
  HttpServer server(
      [&store, &sessions](const HttpServerConfig& c) {
        return std::make_unique<StudyApi>(store, c, &sessions);
      },
      hc);
  if (!is_loopback_address(o.bind))
    std::fprintf(stderr,
                 "gairl study: WARNING: listening on %s, not loopback: participants reach it in "
                 "plain HTTP; put it behind a TLS reverse proxy (docs/study.md)\n",
                 o.bind.c_str());
  const int port = server.start();
  const std::string base = fmt::format("http://{}:{}/", study_host(o.bind), port);
  const std::string link = base + "?" + study.participant_param + "=PARTICIPANT_ID";
  const std::string dashboard = base + "api/admin/dashboard?t=" + hc.token;
  if (o.on_ready) {
    o.on_ready(link, dashboard, port);
  } else {
    std::printf(
        "gairl study: %s, %zu participants so far, store %s\n  participants' link: %s\n  "
        "dashboard (admin): %s\n  download (admin): %sapi/admin/download?t=%s\n  Ctrl-C stops "
        "the server\n",
        study.name.c_str(), store.participants().size(), store.path().string().c_str(),
        link.c_str(), dashboard.c_str(), base.c_str(), hc.token.c_str());
    std::fflush(stdout);
  }
  if (o.handle_signals) wait_for_stop_signal();
  server.stop();
}

}  // namespace gairl
