// LiveSession, show()'s frame: the step counted into its episode, the frame message built and
// published, an episode's end recorded for the learning curve; serve's own feedback source asked
// about the step shown (gairl.serve(feedback=…)).
#include <cmath>

#include "gairl/server/frame_image.h"
#include "gairl/server/live_session.h"
#include "gairl/server/part_texts.h"

namespace gairl {

namespace {
nlohmann::json live_frame_number(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json();
}
}  // namespace

void LiveSession::count_step_locked(const LiveStep& s) {
  if (s.episode != episode_) {
    ep_return_ = 0;
    ep_gairl_return_ = 0;
    ep_length_ = 0;
  }
  // Replay and watch have no GAIRL reward (NaN): it stays null.
  if (std::isfinite(s.gairl_reward)) {
    ep_gairl_return_ += s.gairl_reward;
    gairl_reward_ = s.gairl_reward;
  }
  phase_ = s.phase;
  alpha_ = s.alpha;
  episode_ = s.episode;
  step_ = s.step;
  ep_return_ += s.reward;
  ++ep_length_;
}

nlohmann::json LiveSession::frame_json(const LiveStep& s, const DisplayFrame* display, int64_t id,
                                       double t) {
  nlohmann::json frame = {{"id", id},
                          {"episode", s.episode},
                          {"step", s.step},
                          {"phase", s.phase},
                          {"alpha", s.alpha},
                          {"reward", s.reward},
                          {"gairl_reward", live_frame_number(s.gairl_reward)},
                          {"terminated", s.terminated},
                          {"truncated", s.truncated},
                          {"t", t},
                          {"scene", frame_scene_json(s.env)},
                          {"part", display ? display->part : part_of_phase(s.phase)},
                          {"display_episode", display ? display->episode : s.episode}};
  if (display) {
    frame["h"] = live_frame_number(display->h);
    frame["policy"] = display->policy;
  }
  return frame;
}

void LiveSession::record_frame_locked(const LiveStep& s, nlohmann::json frame) {
  frame["return"] = ep_return_;
  // Null until a GAIRL reward was shown (always in replay and watch sessions).
  const nlohmann::json gairl_return =
      gairl_reward_.is_null() ? nlohmann::json() : nlohmann::json(ep_gairl_return_);
  frame["gairl_return"] = gairl_return;
  last_frame_ = sse("frame", frame);
  push_message(last_frame_);
  if (s.terminated || s.truncated) {
    nlohmann::json episode = {{"episode", s.episode}, {"phase", s.phase},
                              {"return", ep_return_}, {"gairl_return", gairl_return},
                              {"length", ep_length_}, {"terminated", s.terminated}};
    episodes_.push_back(episode);
    if (episodes_.size() > config_.max_episodes) episodes_.erase(episodes_.begin());
    publish("episode", episode);  // under mu_ too: a new watcher's snapshot has it or will get it
  }
}

nlohmann::json LiveSession::press_counts_json(const WebFeedbackStats& st) {
  return {{"presses", st.presses}, {"goal", st.goal},     {"good", st.good},
          {"bad", st.bad},         {"fail", st.fail},     {"events", st.events},
          {"credited_steps", st.events}};
}

void LiveSession::ask_extra_source(WebFeedbackSource& source, const LiveStep& s,
                                   const DisplayFrame* display, double t) {
  ShownStep step;
  if (display) {  // session pace: the display's own step
    step.run = source.run_id();
    step.obs = display->pair.obs;
    step.action = s.env.action_space().decode(display->pair.action.data());
    step.next_obs = display->next_obs;
    step.reward = s.reward;
    step.terminated = s.terminated;
    step.truncated = s.truncated;
  } else {  // display pace: the run's step, observed by the source just before it is shown
    step = source.last_observed_step();
    // A step the run did not hand to feedback (Part 2 with feedback.part2 = false): none.
    if (step.id() != StepId{s.episode, s.step}) return;
  }
  step.episode = s.episode;
  step.step = s.step;
  step.shown_time = t;
  for (const PressResult& p : source.ask_extra_source(step, t, wall_time()))
    publish("feedback", {{"press", p.press},
                         {"value", p.value},
                         {"tag", source.extra_tag()},
                         {"counts", press_counts_json(source.stats())}});
}

}  // namespace gairl
