// What feeds one LiveSession of `gairl serve`, apart from its server: the session-paced (or
// display-paced) GAIRL training runs, the playback of a saved policy or of random actions
// (watch), and a thread to run either on. `gairl serve` runs one; `gairl study` one per
// participant's live step (study_sessions.h).
#pragma once

#include <exception>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "gairl/pipeline/gairl_trainer.h"
#include "gairl/server/live_session.h"
#include "gairl/server/serve.h"

namespace gairl {

class Env;
class Policy;
class WebFeedbackSource;

// The live session of a training run of `cfg` under `o` (its fps, minutes, part1_share) at
// `pace`: mode "train", the parts' texts, the session plan.
LiveSessionConfig training_session_config(const ServeOptions& o, const GairlRunConfig& cfg,
                                          const std::string& pace);

// Training runs in `out`, one per reset (run-`first`, run-`first`+1, …), until the session stops
// or a run finishes; the first is computed again from its recorded feedback when `resume`.
// Returns the finished run's result (session_result, also printed to stdout when `print`), or
// null when the session was stopped. Throws the run's gairl::Error (the session's status
// "error" then).
nlohmann::json serve_training(const ServeOptions& o, const GairlRunConfig& cfg,
                              const std::filesystem::path& out, LiveSession& session,
                              const std::string& pace, int first, bool resume, bool print = true);

// A saved policy (replay) or random actions (watch, `policy` null), episode after episode, until
// o.episodes are shown (0: no limit), `seconds` of session time have passed (0: no limit) or the
// session stops. `presses` (watch): the page's presses are taken, acknowledged and logged there,
// and train nothing (a study's practice round).
void serve_playback(const ServeOptions& o, Env& env, const Policy* policy, LiveSession& session,
                    std::shared_ptr<WebFeedbackSource> presses = nullptr, double seconds = 0);

// The presses log of a watch session: `log` (a new file) with the header of a web log of task
// `env` under o.credit, its run named `run`.
std::shared_ptr<WebFeedbackSource> watch_press_source(const ServeOptions& o, const std::string& env,
                                                      const std::filesystem::path& log,
                                                      const std::string& run);

// The entries `prefix`N (N a number of at most 5 digits) below `dir` (`dirs_only`: folders only),
// N ascending, with N: a serve folder's run-N, a study step's restart-K.
std::vector<std::pair<int, std::filesystem::path>> serve_numbered_entries(
    const std::filesystem::path& dir, const std::string& prefix, bool dirs_only = true);

// One run of a live session (`body`: serve_training or serve_playback) on a thread of its own.
// The thread ends when the body returns or throws; `on_end` is then called on it (after done()
// turned true), so an owner can reap it.
class ServeRun {
 public:
  using Body = std::function<nlohmann::json()>;
  ServeRun(LiveSession& session, Body body, std::function<void()> on_end = {});
  ~ServeRun();  // stop() unless done, and join()
  ServeRun(const ServeRun&) = delete;
  ServeRun& operator=(const ServeRun&) = delete;

  void stop();  // stops the session: the run unwinds from its next step
  // Waits for the thread; rethrows the body's exception (once).
  void join();
  bool done() const;
  nlohmann::json result() const;  // the body's return value (null until done, or on error)
  std::string error() const;      // the body's error message ("" when none)

 private:
  LiveSession& session_;
  mutable std::mutex mu_;
  bool done_ = false;
  nlohmann::json result_;
  std::string error_;
  std::exception_ptr exception_;
  std::thread thread_;
};

}  // namespace gairl
