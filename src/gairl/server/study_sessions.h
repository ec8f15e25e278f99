// The live steps of `gairl study` (docs/study.md "Live steps"): per participant and practice or
// session step, a LiveSession with its own HttpApi behind a fresh session token the study holds,
// fed by a ServeRun (serve_run.h) — random actions whose presses train nothing (practice) or a
// session-paced GAIRL run under the participant's condition (session). At most max_concurrent
// session steps run at once; later ones wait in a FIFO queue. A run's end is recorded in the
// store (the step done, with its folder and result) and its thread, session and routes are let
// go; the next in the queue starts.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "gairl/server/http_api.h"
#include "gairl/server/study_store.h"

namespace gairl {

class StudySessions {
 public:
  // `http`: the study server's config (web_dir, max_watchers; each session gets its own token);
  // `out`: the study's folder (sessions go to study_session_dir). Starts nothing yet.
  StudySessions(StudyStore& store, std::filesystem::path out, HttpServerConfig http);
  ~StudySessions();  // stops every live session and joins their threads (nothing is recorded)
  StudySessions(const StudySessions&) = delete;
  StudySessions& operator=(const StudySessions&) = delete;

  // POST /api/live/join: starts (or queues) the live session of `p`'s current step `step_id`
  // (InvalidState: not their current step, or not a practice or session step); joining again
  // returns the same state. `token` is the participant's (their step is recorded under it).
  nlohmann::json join(const StudyParticipant& p, const std::string& token,
                      const std::string& step_id);
  // /api/me's "live": null, or {"step", "mode", "status", "position" (queued), "queued"}.
  nlohmann::json live_json(const StudyParticipant& p) const;
  // True while `p` has a queued or running live session of step `step_id` (its end, not
  // POST /api/done, completes the step).
  bool holds(const StudyParticipant& p, const std::string& step_id) const;
  // A request to `p`'s own live session, `api_path` one of /api/state, /api/events,
  // /api/feedback, /api/control: its HttpApi's answer (an events reply carries the session's
  // stream), or 404 when they have none. The start control's "minutes" is refused (the study
  // fixes the length).
  HttpReply forward(const StudyParticipant& p, const HttpRequestView& request,
                    std::string_view api_path) const;
  // The dashboard's figures of `p`'s running live session: {"step", "presses", "return" (its
  // latest greedy evaluation, null before the first)}; null when none runs.
  nlohmann::json dashboard_live(const StudyParticipant& p) const;
  void set_port(int port);
  int running() const;  // session steps running now

 private:
  struct LiveRoutes;
  struct Live;
  void start_locked(Live& live);  // mu_ held
  // The run thread, at its end: the step recorded, the live session queued for reaping.
  void finished(int arrival);
  void reap_loop();
  nlohmann::json live_json_locked(const Live& live) const;  // mu_ held

  StudyStore& store_;
  const std::filesystem::path out_;
  const HttpServerConfig http_;
  const int max_concurrent_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::map<int, std::unique_ptr<Live>> live_;  // by arrival
  std::deque<int> queue_;                      // arrivals waiting for a session, FIFO
  std::vector<int> ended_;                     // arrivals whose runs ended, to reap
  bool stopping_ = false;
  int port_ = -1;
  std::thread reaper_;
};

}  // namespace gairl
