// `gairl serve`: the session, the HTTP server and the run or replay that feeds them.
#include "gairl/server/serve.h"

#include <fmt/format.h>
#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <limits>
#include <memory>
#include <thread>

#include "gairl/core/error.h"
#include "gairl/core/paths.h"
#include "gairl/core/rng.h"
#include "gairl/envs/registry.h"
#include "gairl/feedback/oracle.h"
#include "gairl/feedback/simulated_trainer.h"
#include "gairl/imitation/controller_demos.h"
#include "gairl/pipeline/gairl_trainer.h"
#include "gairl/rl/policy.h"
#include "gairl/rl/run_output.h"
#include "gairl/server/http_server.h"
#include "gairl/server/live_session.h"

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

std::unique_ptr<FeedbackSource> simulated_source(const GairlRunConfig& c, uint64_t seed) {
  // The same simulated trainer as `gairl run` (the optimal demonstrator's judgement).
  return make_simulated_trainer(c, seed);
}

Action random_action(const Space& s, Rng& rng) {
  if (s.is_discrete()) return Action::discrete(rng.integer(s.n()));
  Vec a(s.dim());
  for (int i = 0; i < s.dim(); ++i) a[i] = static_cast<float>(rng.uniform(s.low()[i], s.high()[i]));
  return Action::box(std::move(a));
}

// Training runs, one per reset, until the session stops or (exit_when_done) a run ends.
void serve_training(const ServeOptions& o, const GairlRunConfig& cfg, const fs::path& out,
                    LiveSession& session) {
  const CreditConfig credit{credit_mode_from_string(o.credit)};
  for (int r = 0;; ++r) {
    const fs::path dir = out / fmt::format("run-{}", r);
    if (fs::exists(dir / "feedback.jsonl") || fs::exists(dir / "feedback-web.jsonl"))
      throw ConfigError("--out " + out.string() + ": " + dir.string() + " already holds a run");
    FeedbackLogHeader header;
    header.run = dir.filename().string();  // run_gairl's run id
    header.env = cfg.env;
    header.scale = feedback_scale(cfg.env);
    header.meta = {{"source", "web"},
                   {"credit", to_string(credit.mode)},
                   {"fps", o.fps},
                   {"seed", cfg.seed},
                   {"simulated", o.simulated}};
    auto source = std::make_shared<WebFeedbackSource>(
        header.run, cfg.env, credit, FeedbackLog::create(dir / "feedback-web.jsonl", header),
        o.simulated ? simulated_source(cfg, static_cast<uint64_t>(cfg.seed) + 3) : nullptr);
    session.begin_run(source, dir.string());
    GairlRunOptions opt;
    opt.out_dir = dir;
    opt.source = source.get();
    opt.gairl_only = true;
    opt.log = [&session](const std::string& line) {
      std::fprintf(stderr, "%s\n", line.c_str());
      session.log(line);
    };
    opt.on_step = [&session](const LiveStep& s) { session.show(s); };
    opt.on_metrics = [&session](const LiveMetrics& m) { session.metrics(m); };
    try {
      const GairlRunResult res = run_gairl(cfg, opt);
      const nlohmann::json& a = res.summary["agents"]["gairl"];
      session.end_run("finished", {{"return", a["eval"]["mean"]},
                                   {"return_std", a["eval"]["std"]},
                                   {"env_steps", a["env_steps"]},
                                   {"feedback", res.summary["feedback"]},
                                   {"run_dir", dir.string()}});
      std::printf("gairl serve: run finished: GAIRL return %.1f ± %.1f; run folder %s\n",
                  a["eval"]["mean"].get<double>(), a["eval"]["std"].get<double>(),
                  dir.string().c_str());
      std::fflush(stdout);
      return;
    } catch (const SessionInterrupted& e) {
      session.end_run(e.stop() ? "stopped" : "reset");
      if (e.stop()) return;
      session.log(
          fmt::format("reset: starting over in {}", (out / fmt::format("run-{}", r + 1)).string()));
    } catch (const Error& e) {
      session.end_run("error", {{"message", e.what()}});
      throw;
    }
  }
}

// A saved policy (replay) or random actions (watch), episode after episode.
void serve_playback(const ServeOptions& o, Env& env, const Policy* policy, LiveSession& session) {
  const char* phase = policy ? "replay" : "watch";
  Rng rng(o.seed + 17);
  for (;;) {
    session.begin_run(nullptr, o.replay);
    try {
      for (int ep = 0; o.episodes == 0 || ep < o.episodes; ++ep) {
        Vec obs = env.reset(o.seed + static_cast<uint64_t>(ep));
        for (int t = 0;; ++t) {
          const Action a = policy ? policy->act(obs) : random_action(env.action_space(), rng);
          const StepResult r = env.step(a);
          session.show(LiveStep{phase, ep, t, env, r.reward, r.terminated, r.truncated, 0.0,
                                std::numeric_limits<double>::quiet_NaN()});
          obs = r.obs;
          if (r.terminated || r.truncated) break;
        }
      }
      session.end_run("finished", {{"episodes", o.episodes}});
      return;
    } catch (const SessionInterrupted& e) {
      session.end_run(e.stop() ? "stopped" : "reset");
      if (e.stop()) return;
    }
  }
}

}  // namespace

void serve(const ServeOptions& o) {
  if (!o.replay.empty() && !o.watch.empty())
    throw ConfigError("--replay and --watch exclude each other");
  if (o.credit != "shown" && o.credit != "deep_tamer")
    throw ConfigError("--credit must be shown or deep_tamer (got " + o.credit + ")");
  if (o.port < 0 || o.port > 65535)
    throw ConfigError(fmt::format("--port must be in [0, 65535] (got {})", o.port));
  if (o.episodes < 0) throw ConfigError("--episodes must be >= 0");

  // Everything a run needs is checked before the server starts.
  LiveSessionConfig sc;
  sc.fps = o.fps;
  GairlRunConfig cfg;
  std::unique_ptr<Policy> policy;
  std::unique_ptr<Env> env;
  fs::path out;
  if (!o.replay.empty()) {
    policy = std::make_unique<Policy>(Policy::load(find_policy_dir(o.replay)));
    sc.mode = "replay";
    sc.env = policy->env_id();
    env = make_env(sc.env);
  } else if (!o.watch.empty()) {
    sc.mode = "watch";
    sc.env = o.watch;
    env = make_env(sc.env);
  } else {
    cfg = load_gairl_config(o.config, o.overrides);
    sc.mode = "train";
    sc.env = cfg.env;
    out = o.out.empty() ? default_run_dir(cfg.env, "serve", static_cast<uint64_t>(cfg.seed))
                        : fs::path(o.out);
    if (o.simulated) (void)simulated_source(cfg, 0);
  }
  LiveSession session(sc);

  HttpServerConfig hc;
  hc.bind = o.bind;
  hc.port = o.port;
  hc.token = make_session_token();
  hc.web_dir = find_data("web/index.html").parent_path();
  hc.max_watchers = o.max_watchers;
  HttpServer server(session, hc);
  if (!is_loopback_address(o.bind))
    std::fprintf(stderr,
                 "gairl serve: WARNING: listening on %s, not loopback: anyone who can reach this "
                 "address and learns the token can watch and train this run (plain HTTP, no "
                 "encryption)\n",
                 o.bind.c_str());
  SignalStopper signals(session, o.handle_signals);
  const int port = server.start();
  const std::string host =
      (o.bind == "0.0.0.0" || o.bind == "::" || o.bind.empty()) ? "127.0.0.1" : o.bind;
  const std::string url =
      fmt::format("http://{}:{}/?token={}",
                  host.find(':') != std::string::npos ? "[" + host + "]" : host, port, hc.token);
  if (o.on_ready) {
    o.on_ready(url, port);
  } else {
    std::printf("gairl serve: %s %s at %.0f fps\n  open %s\n  Ctrl-C stops the server%s\n",
                sc.mode == "train" ? "training" : sc.mode.c_str(), sc.env.c_str(), o.fps,
                url.c_str(), out.empty() ? "" : (" (runs go to " + out.string() + "/)").c_str());
    std::fflush(stdout);
  }

  try {
    if (sc.mode == "train")
      serve_training(o, cfg, out, session);
    else
      serve_playback(o, *env, policy.get(), session);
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
