// `gairl serve`: the session, the HTTP server and the run or replay that feeds them.
#include "gairl/server/serve.h"

#include <fmt/format.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <limits>
#include <memory>
#include <thread>

#include "gairl/core/error.h"
#include "gairl/core/paths.h"
#include "gairl/core/rng.h"
#include "gairl/core/streams.h"
#include "gairl/envs/registry.h"
#include "gairl/feedback/feedback_replay.h"
#include "gairl/feedback/oracle.h"
#include "gairl/feedback/simulated_trainer.h"
#include "gairl/imitation/controller_demos.h"
#include "gairl/pipeline/gairl_trainer.h"
#include "gairl/rl/policy.h"
#include "gairl/rl/run_output.h"
#include "gairl/server/http_server.h"
#include "gairl/server/live_display.h"
#include "gairl/server/live_session.h"
#include "gairl/server/part_texts.h"
#include "gairl/server/serve_run.h"
#include "gairl/server/session_result.h"

namespace gairl {
namespace fs = std::filesystem;

namespace {

// SIGINT/SIGTERM are blocked in every thread and taken by one waiting thread, which stops the
// session; the run then unwinds from its next step (nothing runs inside a signal handler).
class SignalStopper {
 public:
  SignalStopper(LiveSession& session, bool enabled) : session_(session) {
    if (!enabled) return;
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set_, &old_);
    thread_ = std::thread([this] {
      const timespec tick{0, 200'000'000};
      while (!done_) {
        const int sig = sigtimedwait(&set_, nullptr, &tick);
        if (sig == SIGINT || sig == SIGTERM) {
          std::fprintf(stderr, "gairl serve: %s, stopping\n", sig == SIGINT ? "SIGINT" : "SIGTERM");
          session_.stop();
        }
      }
    });
  }
  ~SignalStopper() {
    if (!thread_.joinable()) return;
    done_ = true;
    thread_.join();
    pthread_sigmask(SIG_SETMASK, &old_, nullptr);
  }

 private:
  LiveSession& session_;
  sigset_t set_{}, old_{};
  std::atomic<bool> done_{false};
  std::thread thread_;
};

// A policy folder, or a run folder that holds one.
fs::path find_policy_dir(const fs::path& dir) {
  for (const fs::path& c : {dir, dir / "policy", dir / "policies" / "gairl", dir / "gairl"})
    if (fs::exists(c / "policy.json")) return c;
  throw IoError(fmt::format(
      "--replay {}: no policy.json there nor in policy/, policies/gairl/ or gairl/ below it (a "
      "policy folder as `gairl train` writes, or a run folder holding one)",
      dir.string()));
}

// --out of a new session: a folder that does not exist yet (or is empty) and can be created.
void check_new_serve_folder(const fs::path& out) {
  std::error_code ec;
  if (fs::exists(out, ec)) {
    if (!fs::is_directory(out, ec))
      throw ConfigError("--out " + out.string() + ": exists and is not a folder");
    if (!fs::is_empty(out, ec))
      throw ConfigError("--out " + out.string() +
                        ": exists and is not empty (a session's folder: --resume " + out.string() +
                        " continues it); choose another --out");
  }
  fs::path p = out;
  while (!p.empty() && !fs::exists(p, ec)) p = p.parent_path();
  if (p.empty()) p = ".";
  if (!fs::is_directory(p, ec))
    throw ConfigError("--out " + out.string() + ": cannot be created (" + p.string() +
                      " is not a folder)");
  if (::access(p.c_str(), W_OK | X_OK) != 0)
    throw ConfigError(fmt::format("--out {}: cannot be written ({}: {})", out.string(), p.string(),
                                  std::strerror(errno)));
}

// --resume DIR: K of DIR/run-K, the session's last run, which must be a live run that has not
// finished, started with the same settings.
int killed_serve_run(const fs::path& out, const GairlRunConfig& cfg) {
  const std::string what = "--resume " + out.string();
  std::error_code ec;
  if (!fs::is_directory(out, ec)) throw ConfigError(what + ": no such folder");
  const auto runs = serve_numbered_entries(out, "run-", false);
  const int last = runs.empty() ? -1 : runs.back().first;
  if (last < 0) throw ConfigError(what + ": no run-N folder there (not a gairl serve folder)");
  const fs::path dir = out / fmt::format("run-{}", last);
  if (!fs::exists(dir / "feedback-web.jsonl"))
    throw ConfigError(what + ": " + dir.string() + " has no feedback-web.jsonl (not a live run)");
  if (fs::exists(dir / "summary.json"))
    throw ConfigError(what + ": " + dir.string() +
                      " finished already (summary.json); nothing to resume");
  // A session-paced run's presses name the display's steps, whose (s, a) are in no log: the run
  // cannot be computed again with them.
  const nlohmann::json& meta = load_feedback_log(dir / "feedback-web.jsonl").header.meta;
  if (meta.value("pace", std::string("display")) == "session")
    throw ConfigError(what + ": " + dir.string() +
                      " was a --pace session run, which cannot be computed again (its presses "
                      "were on the display's own steps, which are not recorded); only --pace "
                      "display sessions resume");
  check_resumed_settings(dir, cfg, what);
  return last;
}

void check_serve_options(const ServeOptions& o) {
  if (!o.replay.empty() && !o.watch.empty())
    throw ConfigError("--replay and --watch exclude each other");
  if (o.credit != "shown" && o.credit != "deep_tamer")
    throw ConfigError("--credit must be shown or deep_tamer (got " + o.credit + ")");
  check_session_settings(o.pace, SessionPlan{o.minutes, o.part1_share, {0, 0}});
  if (o.port < 0 || o.port > 65535)
    throw ConfigError(fmt::format("--port must be in [0, 65535] (got {})", o.port));
  if (o.episodes < 0) throw ConfigError("--episodes must be >= 0");
  if (o.wait_start && (!o.replay.empty() || !o.watch.empty()))
    throw ConfigError("--wait-start waits to start training; --replay and --watch train nothing");
  if (!o.resume.empty() && (!o.replay.empty() || !o.watch.empty()))
    throw ConfigError("--resume continues a training session; --replay and --watch train nothing");
  if (o.feedback && (!o.replay.empty() || !o.watch.empty()))
    throw ConfigError(o.feedback_tag + ": a feedback source trains a session; replay and watch "
                                       "train nothing");
  if (!o.resume.empty() && !o.out.empty() && fs::path(o.out) != fs::path(o.resume))
    throw ConfigError("--resume DIR continues the session in DIR; leave out --out");
}

// What the session will run, loaded and checked before the server starts: a saved policy
// (replay), an environment (watch) or a training config with its output folder (train).
struct ServePlan {
  LiveSessionConfig sc;
  GairlRunConfig cfg;
  std::unique_ptr<Policy> policy;
  std::unique_ptr<Env> env;
  fs::path out;
  int first_run = 0;  // run-N to start with (--resume: the killed one)
};

ServePlan plan_serve(const ServeOptions& o) {
  ServePlan p;
  p.sc.fps = o.fps;
  if (!o.replay.empty()) {
    p.policy = std::make_unique<Policy>(Policy::load(find_policy_dir(o.replay)));
    p.sc.mode = "replay";
    p.sc.env = p.policy->env_id();
    p.env = make_env(p.sc.env);
  } else if (!o.watch.empty()) {
    p.sc.mode = "watch";
    p.sc.env = o.watch;
    p.env = make_env(p.sc.env);
  } else {
    p.cfg = load_gairl_config(o.config, o.overrides);
    // --resume computes the killed run again in lockstep: only display-paced runs resume.
    p.sc = training_session_config(o, p.cfg, o.resume.empty() ? o.pace : "display");
    if (!o.resume.empty()) {
      p.out = o.resume;
      p.first_run = killed_serve_run(p.out, p.cfg);
    } else {
      p.out = o.out.empty() ? default_run_dir(p.cfg.env, "serve", static_cast<uint64_t>(p.cfg.seed))
                            : fs::path(o.out);
      check_new_serve_folder(p.out);
    }
    if (o.simulated) (void)make_simulated_trainer(p.cfg, 0);
  }
  return p;
}

HttpServerConfig serve_http_config(const ServeOptions& o) {
  HttpServerConfig hc;
  hc.bind = o.bind;
  hc.port = o.port;
  hc.token = make_session_token();
  hc.web_dir = find_data("web/index.html").parent_path();
  hc.max_watchers = o.max_watchers;
  return hc;
}

// The page's address with the session token; a wildcard bind is reached on 127.0.0.1.
std::string serve_page_url(const std::string& bind, int port, const std::string& token) {
  const std::string host = (bind == "0.0.0.0" || bind == "::" || bind.empty()) ? "127.0.0.1" : bind;
  return fmt::format("http://{}:{}/?token={}",
                     host.find(':') != std::string::npos ? "[" + host + "]" : host, port, token);
}

void announce_serve(const ServeOptions& o, const ServePlan& p, const std::string& url, int port) {
  if (o.on_ready) {
    o.on_ready(url, port);
    return;
  }
  const std::string pace = p.sc.mode != "train" ? ""
                           : p.sc.pace == "session"
                               ? fmt::format(", a {:g}-minute session", p.sc.plan.minutes)
                               : ", paced to the display";
  std::printf("gairl serve: %s %s at %.0f fps%s%s\n  open %s\n  Ctrl-C stops the server%s\n",
              p.sc.mode == "train" ? "training" : p.sc.mode.c_str(), p.sc.env.c_str(), o.fps,
              pace.c_str(), o.wait_start ? " (waiting for Start on the page)" : "", url.c_str(),
              p.out.empty() ? "" : (" (runs go to " + p.out.string() + "/)").c_str());
  std::fflush(stdout);
}

}  // namespace

void serve(const ServeOptions& o) {
  check_serve_options(o);
  ServePlan p = plan_serve(o);
  LiveSession session(p.sc);
  const HttpServerConfig hc = serve_http_config(o);
  HttpServer server(session, hc);
  if (!is_loopback_address(o.bind))
    std::fprintf(stderr,
                 "gairl serve: WARNING: listening on %s, not loopback: anyone who can reach this "
                 "address and learns the token can watch and train this run (plain HTTP, no "
                 "encryption)\n",
                 o.bind.c_str());
  SignalStopper signals(session, o.handle_signals);
  // ServeOptions::on_session: the session now, nullptr as serve() unwinds (before its end).
  const std::unique_ptr<LiveSession, std::function<void(LiveSession*)>> session_hook(
      o.on_session ? &session : nullptr, [&o](LiveSession*) { o.on_session(nullptr); });
  if (session_hook) o.on_session(&session);
  const int port = server.start();
  announce_serve(o, p, serve_page_url(o.bind, port, hc.token), port);

  try {
    ServeRun run(session, [&]() -> nlohmann::json {
      if (p.sc.mode == "train" && o.wait_start && !session.wait_for_start())
        return nullptr;  // stopped before the page's Start: nothing was trained
      if (p.sc.mode == "train")
        return serve_training(o, p.cfg, p.out, session, p.sc.pace, p.first_run, !o.resume.empty());
      serve_playback(o, *p.env, p.policy.get(), session);
      return nullptr;
    });
    run.join();
  } catch (...) {
    session.stop();
    server.stop();
    throw;
  }
  if (!o.exit_when_done && !session.stopped()) {
    std::printf("gairl serve: the page stays up with the result; Ctrl-C stops the server\n");
    std::fflush(stdout);
    session.wait_stopped();
  }
  session.stop();
  server.stop();
}

}  // namespace gairl
