// `gairl serve`: a GAIRL training run whose feedback comes from the live page (optionally mixed
// with the simulated trainer), or a saved policy / random actions shown without training; the
// HTTP server, the session token and the run folders around it.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace gairl {

class FeedbackSource;
class LiveSession;

struct ServeOptions {
  std::string config;                  // GAIRL config (TOML); "" = the built-in default
  std::vector<std::string> overrides;  // --set key=value
  std::string bind = "127.0.0.1";      // listen address; another than loopback only when asked
  int port = 8765;                     // 0 = any free port (tests)
  double fps = 15;                     // frame rate the shown steps run at (HIPPO Gym: 15)
  // "session" (default): the learner runs at compute speed, its budget spread over `minutes`
  // (Part 1 gets part1_share of them), and the page shows its current policy acting in an
  // environment of its own; "display": the page shows the learner's own steps and training
  // goes at the frame rate (lockstep, HIPPO Gym's way; the only pace --resume continues).
  std::string pace = "session";
  double minutes = 10;                // session pace: the session's length, in [0.01, 600]
  double part1_share = 0.4;           // session pace: Part 1's share of it, in [0.05, 0.95]
  bool wait_start = false;            // training waits in status "waiting" for the page's Start
                                      // (POST /api/control {"action": "start", "minutes": m})
  std::string out;                    // serve folder; runs go to OUT/run-0, OUT/run-1 (after a
                                      // reset), …; default runs/{env}__serve__{seed}__{time}
  std::string resume;                 // serve folder of a killed session: its last run is
                                      // computed again with the feedback it was given (not
                                      // shown), then goes on live; the same config and --set
                                      // as that session's
  std::string replay;                 // policy folder (or a run folder holding one): show it
                                      // acting, no training
  std::string watch;                  // task id: random actions, no training (the drawing)
  bool simulated = false;             // mix in the simulated trainer's feedback (CartPole-v1)
  std::string credit = "deep_tamer";  // credit assignment of presses: shown | deep_tamer
  int max_watchers = 32;              // SSE streams at once
  int episodes = 0;                   // replay/watch: stop after this many episodes (0: never)
  bool exit_when_done = false;        // stop serving when the run ends (default: keep the
                                      // page up with the result until Ctrl-C)
  uint64_t seed = 0;                  // replay/watch: first episode's seed (episode i: seed+i)
  bool handle_signals = true;         // SIGINT/SIGTERM stop the session cleanly
  // A feedback source of the caller's beside the page (gairl.serve(feedback=…) in Python): made
  // for each training run (its task's id given), asked on every shown step; its presses are
  // credited, logged with the tag `feedback_tag` and trained on as the page's. Training only.
  std::function<std::unique_ptr<FeedbackSource>(const std::string& env)> feedback;
  std::string feedback_tag;
  // Called with the page's address (token included) once the server listens; default: printed.
  std::function<void(const std::string& url, int port)> on_ready;
  // Called with the session before the server listens (before on_ready), and with nullptr just
  // before serve() returns or throws, once the session will take no more calls (gairl.serve in
  // Python: presses, state and stop from another thread go through LiveSession's page-facing
  // calls, feedback(), state(), stop(), hello(), exactly as the HTTP routes do).
  std::function<void(LiveSession*)> on_session;
};

// Runs until the training run ends (exit_when_done), the episodes are shown, or SIGINT/SIGTERM.
// Throws gairl::Error for a bad config, policy folder, address or a failed run.
void serve(const ServeOptions& options);

}  // namespace gairl
