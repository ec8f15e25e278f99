// ServeRun and the runs it feeds a live session with (serve_run.h), moved out of serve.cc.
#include "gairl/server/serve_run.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <utility>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/core/rng.h"
#include "gairl/core/streams.h"
#include "gairl/envs/env.h"
#include "gairl/envs/registry.h"
#include "gairl/feedback/feedback_replay.h"
#include "gairl/feedback/simulated_trainer.h"
#include "gairl/rl/policy.h"
#include "gairl/server/live_display.h"
#include "gairl/server/live_session.h"
#include "gairl/server/part_texts.h"
#include "gairl/server/session_result.h"
#include "gairl/server/web_feedback.h"

namespace gairl {
namespace fs = std::filesystem;

namespace {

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

// The page's source for run folder `dir`: a new web log, or (again: --resume) the killed run's,
// reopened to be appended to, with its earlier presses' numbering continued.
std::shared_ptr<WebFeedbackSource> web_source(const ServeOptions& o, const GairlRunConfig& cfg,
                                              const std::string& pace, const fs::path& dir,
                                              bool again,
                                              const std::vector<FeedbackEvent>& recorded) {
  const CreditConfig credit{credit_mode_from_string(o.credit)};
  FeedbackLogHeader header;
  header.run = dir.filename().string();  // run_gairl's run id
  header.env = cfg.env;
  header.scale = feedback_scale(cfg.env);
  header.meta = {{"source", "web"},  {"credit", to_string(credit.mode)}, {"fps", o.fps},
                 {"seed", cfg.seed}, {"simulated", o.simulated},         {"pace", pace}};
  const fs::path log = dir / "feedback-web.jsonl";
  auto source = std::make_shared<WebFeedbackSource>(
      header.run, cfg.env, credit,
      again ? FeedbackLog::reopen(log) : FeedbackLog::create(log, header),
      o.simulated ? simulated_source(
                        cfg, stream_seed(static_cast<uint64_t>(cfg.seed), Stream::kFeedbackSource))
                  : nullptr);
  if (o.feedback) source->set_extra_source(o.feedback(cfg.env), o.feedback_tag);
  int64_t next = 0;
  for (const FeedbackEvent& e : recorded) next = std::max(next, e.press + 1);
  source->continue_presses(next);
  return source;
}

}  // namespace

nlohmann::json serve_training(const ServeOptions& o, const GairlRunConfig& cfg, const fs::path& out,
                              LiveSession& session, const std::string& pace, int first, bool resume,
                              bool print) {
  for (int r = first;; ++r) {
    const fs::path dir = out / fmt::format("run-{}", r);
    const bool again = resume && r == first;
    if (!again && (fs::exists(dir / "feedback.jsonl") || fs::exists(dir / "feedback-web.jsonl")))
      throw ConfigError("--out " + out.string() + ": " + dir.string() + " already holds a run");
    std::vector<FeedbackEvent> recorded;
    if (again) recorded = recorded_session_feedback(dir, cfg.env);
    auto source = web_source(o, cfg, pace, dir, again, recorded);
    std::unique_ptr<CatchUpFeedback> catch_up;
    if (!recorded.empty()) {
      const StepId last = recorded.back().received_at;
      const size_t n = recorded.size();
      catch_up =
          std::make_unique<CatchUpFeedback>(FeedbackReplay(std::move(recorded)), last, *source);
      const std::string line = fmt::format(
          "resuming {}: computing the run again with its {} recorded feedback events up to "
          "episode {} step {} (not shown), then live",
          dir.string(), n, last.episode, last.step);
      std::fprintf(stderr, "%s\n", line.c_str());
      session.log(line);
    }
    session.begin_run(source, dir.string());
    GairlRunOptions opt;
    opt.out_dir = dir;
    opt.source = catch_up ? static_cast<FeedbackSource*>(catch_up.get()) : source.get();
    opt.continue_live = again;
    opt.gairl_only = true;
    // Session pace: the result is Part 2's best policy by its greedy evaluations (docs/web.md).
    opt.keep_best_part2 = pace == "session";
    opt.log = [&session](const std::string& line) {
      std::fprintf(stderr, "%s\n", line.c_str());
      session.log(line);
    };
    opt.on_step = [&session, c = catch_up.get()](const LiveStep& s) {
      // Steps the page saw before the kill are computed again at full speed, not shown.
      if (c && c->catching_up()) {
        if (session.stopped()) throw SessionInterrupted(true);
        return;
      }
      session.show(s);
    };
    opt.on_metrics = [&session](const LiveMetrics& m) { session.metrics(m); };
    opt.on_eval = [&session](const LiveEval& e) { session.eval(e); };
    // --pace session: the learner runs on the session's schedule, a display thread shows its
    // current policy (the hooks above for the run's own steps are replaced).
    std::unique_ptr<LiveDisplay> display;
    if (pace == "session") {
      display = std::make_unique<LiveDisplay>(session, cfg);
      display->attach(opt, *source);
      display->start();
    }
    try {
      const GairlRunResult res = run_gairl(cfg, opt);
      if (display) display->finish();
      const nlohmann::json result = session_result(res.summary, dir);
      session.end_run("finished", result);
      if (print) {
        std::fputs(session_result_text(result).c_str(), stdout);
        std::fflush(stdout);
      }
      return result;
    } catch (const SessionInterrupted& e) {
      display.reset();
      session.end_run(e.stop() ? "stopped" : "reset");
      if (e.stop()) return nullptr;
      session.log(
          fmt::format("reset: starting over in {}", (out / fmt::format("run-{}", r + 1)).string()));
    } catch (const Error& e) {
      display.reset();
      session.end_run("error", {{"message", e.what()}});
      throw;
    }
  }
}

void serve_playback(const ServeOptions& o, Env& env, const Policy* policy, LiveSession& session,
                    std::shared_ptr<WebFeedbackSource> presses, double seconds) {
  const char* phase = policy ? "replay" : "watch";
  Rng rng(stream_seed(o.seed, Stream::kWatchActions));
  const double until = seconds > 0 ? session.now() + seconds : 0;
  for (;;) {
    session.begin_run(presses, o.replay);
    try {
      for (int ep = 0; o.episodes == 0 || ep < o.episodes; ++ep) {
        Vec obs = env.reset(o.seed + static_cast<uint64_t>(ep));
        for (int t = 0;; ++t) {
          const Action a = policy ? policy->act(obs) : random_action(env.action_space(), rng);
          const StepResult r = env.step(a);
          session.show(LiveStep{phase, ep, t, env, r.reward, r.terminated, r.truncated, 0.0,
                                std::numeric_limits<double>::quiet_NaN()});
          obs = r.obs;
          // The presses are acknowledged and logged; nothing takes them to train.
          if (presses) (void)presses->take_feedback();
          if (until > 0 && session.now() >= until) {
            session.end_run("finished", {{"episodes", ep + 1}, {"seconds", seconds}});
            return;
          }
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

LiveSessionConfig training_session_config(const ServeOptions& o, const GairlRunConfig& cfg,
                                          const std::string& pace) {
  LiveSessionConfig sc;
  sc.fps = o.fps;
  sc.mode = "train";
  sc.env = cfg.env;
  sc.parts = part_texts_json({make_env(cfg.env)->action_space().is_discrete(), cfg.alpha1,
                              cfg.alpha, std::string(setting_name(cfg.part2.prefill))});
  sc.pace = pace;
  sc.plan = SessionPlan{o.minutes, o.part1_share, {cfg.gail.total_steps, cfg.part2.total_steps}};
  return sc;
}

std::vector<std::pair<int, fs::path>> serve_numbered_entries(const fs::path& dir,
                                                             const std::string& prefix,
                                                             bool dirs_only) {
  std::vector<std::pair<int, fs::path>> found;
  std::error_code ec;
  const size_t k = prefix.size();
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() > k && name.size() < k + 6 && name.rfind(prefix, 0) == 0 &&
        name.find_first_not_of("0123456789", k) == std::string::npos &&
        (!dirs_only || e.is_directory()))
      found.emplace_back(std::stoi(name.substr(k)), e.path());
  }
  std::sort(found.begin(), found.end());
  return found;
}

std::shared_ptr<WebFeedbackSource> watch_press_source(const ServeOptions& o, const std::string& env,
                                                      const fs::path& log, const std::string& run) {
  const CreditConfig credit{credit_mode_from_string(o.credit)};
  FeedbackLogHeader header;
  header.run = run;
  header.env = env;
  header.scale = feedback_scale(env);
  header.meta = {{"source", "web"}, {"credit", to_string(credit.mode)},
                 {"fps", o.fps},    {"seed", o.seed},
                 {"pace", "watch"}, {"trains", false}};
  return std::make_shared<WebFeedbackSource>(run, env, credit, FeedbackLog::create(log, header));
}

ServeRun::ServeRun(LiveSession& session, Body body, std::function<void()> on_end)
    : session_(session) {
  thread_ = std::thread([this, body = std::move(body), on_end = std::move(on_end)] {
    nlohmann::json result;
    std::string error;
    std::exception_ptr ex;
    try {
      result = body();
    } catch (const std::exception& e) {
      error = e.what();
      ex = std::current_exception();
    }
    {
      std::lock_guard lk(mu_);
      result_ = std::move(result);
      error_ = std::move(error);
      exception_ = ex;
      done_ = true;
    }
    if (on_end) on_end();
  });
}

ServeRun::~ServeRun() {
  if (!done()) stop();
  if (thread_.joinable()) thread_.join();
}

void ServeRun::stop() { session_.stop(); }

void ServeRun::join() {
  if (thread_.joinable()) thread_.join();
  std::exception_ptr ex;
  {
    std::lock_guard lk(mu_);
    std::swap(ex, exception_);
  }
  if (ex) std::rethrow_exception(ex);
}

bool ServeRun::done() const {
  std::lock_guard lk(mu_);
  return done_;
}

nlohmann::json ServeRun::result() const {
  std::lock_guard lk(mu_);
  return result_;
}

std::string ServeRun::error() const {
  std::lock_guard lk(mu_);
  return error_;
}

}  // namespace gairl
