// LiveSession: pacing, controls, feedback hand-in and the SSE message ring of `gairl serve`.
#include "gairl/server/live_session.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <optional>
#include <set>
#include <utility>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/server/part_texts.h"
#include "gairl/server/shown_log.h"

namespace gairl {

namespace {
constexpr size_t kLogLines = 50;  // progress lines kept for a new watcher

double wall_clock() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Rejects keys other than `allowed`, naming the first unknown one.
void only_keys(const nlohmann::json& body, const std::set<std::string>& allowed,
               const std::string& what) {
  if (!body.is_object()) throw ConfigError(what + ": the body must be a JSON object");
  for (const auto& [k, v] : body.items())
    if (!allowed.count(k)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw ConfigError(fmt::format("{}: unknown key '{}' (expected {})", what, k, list));
    }
}
}  // namespace

std::string LiveSession::sse(const std::string& event, const nlohmann::json& data) {
  // replace: a log line with invalid UTF-8 must not take the stream down.
  return "event: " + event +
         "\ndata: " + data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n\n";
}

LiveSession::LiveSession(LiveSessionConfig config)
    : config_(std::move(config)), epoch_(Clock::now()), fps_(config_.fps) {
  if (!(config_.fps >= 1 && config_.fps <= 1000))
    throw ConfigError(fmt::format("--fps must be in [1, 1000] (got {})", config_.fps));
  check_session_settings(config_.pace, config_.plan);
  if (config_.mode != "train" && config_.mode != "replay" && config_.mode != "watch")
    throw ConfigError("live session mode must be train, replay or watch (got " + config_.mode +
                      ")");
}

double LiveSession::now() const {
  return std::chrono::duration<double>(Clock::now() - epoch_).count();
}

void LiveSession::publish(const std::string& event, const nlohmann::json& data) {
  push_message(sse(event, data));
  notify_watchers();
}

void LiveSession::push_message(std::string text) {
  std::lock_guard lk(hub_mu_);
  ring_.emplace_back(++seq_, std::move(text));
  if (ring_.size() > config_.ring) ring_.pop_front();
}

void LiveSession::notify_watchers() {
  hub_cv_.notify_all();
  std::lock_guard lk(hook_mu_);
  if (hook_) hook_();
}

void LiveSession::set_message_hook(std::function<void()> hook) {
  std::lock_guard lk(hook_mu_);
  hook_ = std::move(hook);
}

std::vector<std::string> LiveSession::wait_messages(int64_t& cursor,
                                                    std::chrono::milliseconds timeout,
                                                    bool& closed) const {
  std::unique_lock lk(hub_mu_);
  hub_cv_.wait_for(lk, timeout, [&] { return closed_ || seq_ > cursor; });
  closed = closed_;
  std::vector<std::string> out;
  // A watcher that fell more than the ring behind skips what it missed (frames are disposable;
  // a reconnect's "state" snapshot restores the curve).
  for (const auto& [seq, text] : ring_)
    if (seq > cursor) out.push_back(text);
  cursor = seq_;
  return out;
}

std::vector<std::string> LiveSession::hello(int64_t& cursor) const {
  // Under both locks (order mu_ → hub_mu_, as in show()), so the snapshot, the last frame and the
  // cursor agree: the watcher then reads exactly the messages that came after them.
  std::lock_guard lk(mu_);
  std::lock_guard hk(hub_mu_);
  cursor = seq_;
  nlohmann::json s = status_locked();
  s["episodes"] = episodes_;
  s["log"] = nlohmann::json(std::vector<std::string>(log_lines_.begin(), log_lines_.end()));
  std::vector<std::string> out = {sse("state", s)};
  if (!last_frame_.empty()) out.push_back(last_frame_);
  return out;
}

void LiveSession::begin_run(std::shared_ptr<WebFeedbackSource> source, std::string run_dir) {
  nlohmann::json s;
  {
    std::lock_guard lk(mu_);
    source_ = std::move(source);
    run_dir_ = std::move(run_dir);
    shown_.reset();
    if (config_.pace == "session" && source_ && !run_dir_.empty())
      shown_ = std::make_shared<ShownLog>(std::filesystem::path(run_dir_) / kShownLogFile,
                                          config_.env, std::filesystem::path(run_dir_).filename());
    reset_ = false;
    status_ = config_.mode == "train" ? "training" : "playing";
    episodes_ = nlohmann::json::array();
    episode_ = step_ = -1;
    ep_return_ = 0;
    ep_gairl_return_ = 0;
    ep_length_ = 0;
    result_ = nullptr;
    hrn_loss_ = accuracy_ = gairl_reward_ = eval_ = h_agree_ = progress_ = nullptr;
    h_updates_ = 0;
    part_ = 0;
    clock_ = SessionClock(config_.plan);
    if (paused_) clock_.pause(now());
    last_progress_ = -1e9;
    display_closed_ = false;
    s = status_locked();
  }
  publish("run", s);
}

void LiveSession::end_run(const std::string& status, const nlohmann::json& detail) {
  nlohmann::json s;
  std::shared_ptr<ShownLog> shown;
  {
    std::lock_guard lk(mu_);
    shown = std::move(shown_);
    status_ = status;
    result_ = detail;
    source_.reset();  // feedback after the run is refused (409)
    s = status_locked();
    s["result"] = detail;
  }
  try {
    if (shown) shown->close();  // the display episode on screen when the run ended
  } catch (const Error& e) {
    log(e.what());  // the run is over: its end is reported, this line with it
  }
  publish("status", s);
}

void LiveSession::start_part(int part) {
  nlohmann::json text;
  {
    std::lock_guard lk(mu_);
    if (part == part_) return;
    part_ = part;
    if (part >= 1 && static_cast<size_t>(part) <= config_.parts.size())
      text = config_.parts[part - 1];
  }
  if (text.is_null()) return;
  publish("part", text);
  log(text.value("title", ""));
}

void LiveSession::log(const std::string& line) {
  {
    std::lock_guard lk(mu_);
    log_lines_.push_back(line);
    if (log_lines_.size() > kLogLines) log_lines_.pop_front();
  }
  publish("log", {{"line", line}, {"t", now()}});
}

void LiveSession::metrics(const LiveMetrics& m) {
  nlohmann::json j;
  {
    std::lock_guard lk(mu_);
    if (m.hrn_loss && std::isfinite(*m.hrn_loss)) hrn_loss_ = *m.hrn_loss;
    h_updates_ = m.h_updates;
    // D learns in Part 1 only: in Part 2 its accuracies stay Part 1's last, labelled so.
    if (m.d_expert && m.d_generator)
      accuracy_ = {{"expert", *m.d_expert}, {"generator", *m.d_generator}, {"part", 1}};
    j = metrics_locked();
  }
  j["phase"] = m.phase;
  j["part"] = part_of_phase(m.phase);
  j["t"] = now();
  publish("metrics", j);
}

nlohmann::json LiveSession::metrics_locked() const {
  return {{"hrn_loss", hrn_loss_},         {"h_updates", h_updates_}, {"accuracy", accuracy_},
          {"gairl_reward", gairl_reward_}, {"eval", eval_},           {"h_agree", h_agree_}};
}

void LiveSession::close_display() {
  {
    std::lock_guard lk(mu_);
    display_closed_ = true;
  }
  cv_.notify_all();
}

bool LiveSession::show(const LiveStep& s, const DisplayFrame* display) {
  // Session pace: the learner's part (learner_step) is the part; the display may still show the
  // previous part's policy for a moment.
  if (config_.pace != "session") start_part(part_of_phase(s.phase));
  std::shared_ptr<WebFeedbackSource> source;
  std::shared_ptr<ShownLog> shown;
  int64_t id = 0;
  double t = 0;
  {
    std::unique_lock lk(mu_);
    for (;;) {
      if (stop_ || reset_) throw SessionInterrupted(stop_);
      if (display && display_closed_) return false;
      if (paused_) {
        cv_.wait(lk);
        continue;
      }
      // Due one frame period after the last frame; a step that took longer (a TRPO or DQN
      // update in between) is shown at once, without catching up on the lost time.
      const double due = last_shown_ + 1.0 / fps_;
      const double wait = due - now();
      if (wait <= 0) break;
      cv_.wait_for(lk, std::chrono::duration<double>(wait));
    }
    t = now();
    last_shown_ = t;
    id = frames_++;
    source = source_;
    shown = shown_;
    count_step_locked(s);
  }
  if (shown && display) shown->add(id, t, s, *display);
  if (source && display) source->remember(StepId{s.episode, s.step}, display->pair);
  if (source) source->shown(id, StepId{s.episode, s.step}, t);
  nlohmann::json frame = frame_json(s, display, id, t);
  {
    std::lock_guard lk(mu_);
    record_frame_locked(s, std::move(frame));
    notify_watchers();
  }
  if (source && source->has_extra_source()) ask_extra_source(*source, s, display, t);
  return true;
}

double LiveSession::wall_time() { return wall_clock(); }

nlohmann::json LiveSession::feedback(const nlohmann::json& body) {
  const std::string what = "POST /api/feedback";
  only_keys(body, {"value", "step_id", "client_time", "shown_time"}, what);
  auto number = [&](const char* key, bool required) -> std::optional<double> {
    auto it = body.find(key);
    if (it == body.end()) {
      if (required) throw ConfigError(fmt::format("{}: '{}' is required", what, key));
      return std::nullopt;
    }
    if (!it->is_number())
      throw ConfigError(
          fmt::format("{}: '{}' must be a number (got {})", what, key, json_excerpt(*it)));
    return it->get<double>();
  };
  PressRequest r;
  r.value = *number("value", true);
  auto sid = body.find("step_id");
  if (sid == body.end() || !sid->is_number_integer())
    throw ConfigError(what + ": 'step_id' must be the integer id of a shown frame");
  r.frame = sid->get<int64_t>();
  r.client_time = *number("client_time", true);
  r.client_shown_time = number("shown_time", false);

  std::shared_ptr<WebFeedbackSource> source;
  {
    std::lock_guard lk(mu_);
    source = source_;
  }
  if (!source)
    throw InvalidState(config_.mode == "train" ? what + ": no training run is taking feedback now"
                                               : what + ": this session only shows a policy (" +
                                                     config_.mode + "); there is nothing to train");
  const PressResult p = source->press(r, now(), wall_clock());
  nlohmann::json steps = nlohmann::json::array();
  for (const StepWeight& w : p.weights)
    steps.push_back({{"episode", w.id.episode}, {"step", w.id.step}, {"weight", w.weight}});
  const nlohmann::json counts = press_counts_json(source->stats());
  publish("feedback", {{"press", p.press}, {"value", r.value}, {"counts", counts}});
  return {{"ok", true},
          {"press", p.press},
          {"value", r.value},
          {"credited", steps},
          {"received_at", {{"episode", p.received_at.episode}, {"step", p.received_at.step}}},
          {"counts", counts},
          {"log", source->log_path().filename().string()}};
}

nlohmann::json LiveSession::control(const nlohmann::json& body) {
  const std::string what = "POST /api/control";
  only_keys(body, {"action", "fps", "minutes"}, what);
  auto a = body.find("action");
  if (a == body.end() || !a->is_string())
    throw ConfigError(what + ": 'action' must be one of pause, resume, reset, speed, start");
  const std::string action = a->get<std::string>();
  double fps = 0;
  if (action == "speed") {
    auto f = body.find("fps");
    if (f == body.end() || !f->is_number())
      throw ConfigError(what + ": speed needs 'fps', a number of frames per second");
    fps = f->get<double>();
    if (!(fps >= 1 && fps <= config_.max_fps))
      throw ConfigError(fmt::format("{}: fps must be in [1, {}] (got {})", what, config_.max_fps,
                                    json_excerpt(*f)));
  } else if (body.contains("fps")) {
    throw ConfigError(what + ": 'fps' belongs to the speed action only");
  } else if (action != "pause" && action != "resume" && action != "reset" && action != "start") {
    throw ConfigError(fmt::format(
        "{}: unknown action '{}' (expected pause, resume, reset, speed or start)", what, action));
  }
  if (action != "start" && body.contains("minutes"))
    throw ConfigError(what + ": 'minutes' belongs to the start action only");
  // The change is logged (the page's log and, durably, the web log) before it takes effect.
  std::pair<nlohmann::json, std::string> change;
  std::shared_ptr<WebFeedbackSource> source;
  {
    std::lock_guard lk(mu_);
    change = control_change_locked(action, fps);
    source = source_;
  }
  if (source && !change.first.is_null()) source->control(change.first);
  nlohmann::json s;
  std::optional<nlohmann::json> progress;
  {
    std::lock_guard lk(mu_);
    if (action == "start") {
      config_.plan.minutes = start_minutes_locked(body);
      waiting_ = false;
      status_ = "starting";
      change.second = fmt::format("start: a {:g}-minute session", config_.plan.minutes);
    }
    if (action == "pause") {
      paused_ = true;
      clock_.pause(now());
    }
    if (action == "resume") {
      paused_ = false;
      clock_.resume(now());
    }
    if (action == "reset") reset_ = true;
    if (action == "speed") fps_ = fps;
    if (config_.pace == "session" && status_ == "training" && part_ > 0)
      progress = progress_locked(true);
    s = status_locked();
  }
  cv_.notify_all();
  publish("status", s);
  if (!change.second.empty()) log(change.second);
  if (progress) publish("progress", *progress);
  return {{"ok", true}, {"action", action}, {"state", s}};
}

std::pair<nlohmann::json, std::string> LiveSession::control_change_locked(const std::string& action,
                                                                          double fps) const {
  nlohmann::json record = {
      {"control", action}, {"t", now()}, {"time_received", wall_clock()}, {"frames", frames_}};
  if (action == "speed" && fps != fps_) {
    record["from_fps"] = fps_;
    record["fps"] = fps;
    record["note"] =
        "the header's meta.fps is the session's first frame rate; from here on it is fps";
    return {record, fmt::format("speed {:g} → {:g} fps", fps_, fps)};
  }
  if (action == "pause" && !paused_) return {record, "paused"};
  if (action == "resume" && paused_) return {record, "resumed"};
  return {nullptr, ""};
}

nlohmann::json LiveSession::status_locked() const {
  nlohmann::json j = {{"mode", config_.mode},
                      {"env", config_.env},
                      {"status", status_},
                      {"run_dir", run_dir_},
                      {"paused", paused_},
                      {"fps", fps_},
                      {"max_fps", config_.max_fps},
                      {"frames", frames_},
                      {"phase", phase_},
                      {"part", part_},
                      {"parts", config_.parts},
                      {"alpha", alpha_},
                      {"episode", episode_},
                      {"step", step_},
                      {"watchers", watchers.load()},
                      {"episodes_done", episodes_.size()},
                      {"pace", config_.pace}};
  const auto now_us = std::chrono::duration_cast<std::chrono::microseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  status_rev_ = std::max<int64_t>(status_rev_ + 1, now_us);
  j["rev"] = status_rev_;
  if (config_.pace == "session") {
    j["minutes"] = config_.plan.minutes;
    j["part1_share"] = config_.plan.part1_share;
    if (!progress_.is_null()) j["progress"] = progress_;
  }
  // A watch session taking presses (a study's practice round) shows the keys too.
  if (config_.mode == "train" || source_) {
    const int n = feedback_scale(config_.env);
    j["keys"] = {{"goal", n}, {"good", 1}, {"bad", -1}, {"fail", -n}};
  } else {
    j["keys"] = nullptr;
  }
  if (source_) {
    const WebFeedbackStats st = source_->stats();
    j["feedback"] = {{"presses", st.presses},
                     {"goal", st.goal},
                     {"good", st.good},
                     {"bad", st.bad},
                     {"fail", st.fail},
                     {"events", st.events},
                     {"credited_steps", st.events},
                     {"delivered", st.delivered},
                     {"simulated", st.simulated}};
  } else {
    j["feedback"] = nullptr;
  }
  // Null until the learners report them (and always in replay/watch): the page shows "—".
  j["metrics"] = metrics_locked();
  if (!result_.is_null()) j["result"] = result_;
  return j;
}

nlohmann::json LiveSession::state() const {
  std::lock_guard lk(mu_);
  nlohmann::json j = status_locked();
  j["episodes"] = episodes_;
  j["log"] = nlohmann::json(std::vector<std::string>(log_lines_.begin(), log_lines_.end()));
  return j;
}

void LiveSession::stop() {
  {
    std::lock_guard lk(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  {
    std::lock_guard lk(hub_mu_);
    closed_ = true;
  }
  notify_watchers();
}

bool LiveSession::stopped() const {
  std::lock_guard lk(mu_);
  return stop_;
}

void LiveSession::wait_stopped() const {
  std::unique_lock lk(mu_);
  cv_.wait(lk, [&] { return stop_; });
}

}  // namespace gairl
