// FeedbackChannel: steps to the feedback source, feedback to the log and the buffer.
#include "gairl/pipeline/feedback_channel.h"

#include <fmt/format.h>

#include <utility>

#include "gairl/core/error.h"

namespace gairl {

namespace {
// Steps kept for resolving feedback: 4 s of Deep TAMER's window at 15 fps is 60 steps; a wide
// margin costs little memory.
constexpr size_t kHistory = 4096;
}  // namespace

void to_json(nlohmann::json& j, const FeedbackCounts& c) {
  j = {{"events", c.events}, {"positive", c.positive},     {"negative", c.negative},
       {"labels", c.labels}, {"unresolved", c.unresolved}, {"h_updates", c.h_updates}};
}

void from_json(const nlohmann::json& j, FeedbackCounts& c) {
  c.events = j.at("events").get<int64_t>();
  c.positive = j.at("positive").get<int64_t>();
  c.negative = j.at("negative").get<int64_t>();
  c.labels = j.at("labels").get<int64_t>();
  c.unresolved = j.at("unresolved").get<int64_t>();
  c.h_updates = j.at("h_updates").get<int64_t>();
}

FeedbackChannel::FeedbackChannel(std::string run_id, FeedbackSource& source,
                                 const Space& action_space, FeedbackLog* log, double fps,
                                 int train_every)
    : run_(std::move(run_id)),
      source_(source),
      act_space_(action_space),
      log_(log),
      dt_(1.0 / fps),
      train_every_(train_every) {
  if (!(fps > 0)) throw ConfigError(fmt::format("feedback: fps must be > 0 (got {})", fps));
  if (train_every < 1)
    throw ConfigError(fmt::format("feedback: train_every must be >= 1 (got {})", train_every));
}

void FeedbackChannel::observe(int episode, int step, const Vec& obs, const Action& action,
                              const Vec& next_obs, double reward, bool terminated, bool truncated) {
  ShownStep s;
  s.run = run_;
  s.episode = offset_ + episode;
  s.step = step;
  s.obs = obs;
  s.action = action;
  // A display at fps: step k of the run appears at k / fps seconds.
  s.shown_time = static_cast<double>(shown_++) * dt_;
  s.next_obs = next_obs;
  s.reward = reward;
  s.terminated = terminated;
  s.truncated = truncated;
  if (s.episode > max_episode_) max_episode_ = s.episode;
  history_[s.id()] = Pair{obs, act_space_.encode(action)};
  order_.push_back(s.id());
  if (order_.size() > kHistory) {
    history_.erase(order_.front());
    order_.pop_front();
  }
  source_.observe(s);
  for (FeedbackEvent& e : source_.take_feedback()) pending_.push_back(std::move(e));
}

bool FeedbackChannel::store_feedback(LabelledPairs& buffer) {
  if (pending_.empty()) return false;
  if (log_ != nullptr) log_->append(pending_);  // durable before it is learnt from
  for (const FeedbackEvent& e : pending_) {
    if (e.press < 0 || e.press != last_press_) {
      ++counts_.events;
      if (e.value > 0) ++counts_.positive;
      if (e.value < 0) ++counts_.negative;
    }
    last_press_ = e.press;
    auto it = history_.find(e.step_id());
    if (it != history_.end()) {
      buffer.add(it->second.obs, it->second.action, e.value, e.weight);
      ++counts_.labels;
    } else if (const std::optional<ShownPair> p = source_.shown_pair(e.step_id())) {
      buffer.add(p->obs, p->action, e.value, e.weight);  // a step the source showed itself
      ++counts_.labels;
    } else {
      ++counts_.unresolved;
    }
  }
  pending_.clear();
  return true;
}

void FeedbackChannel::save_state(TensorMap& tensors, nlohmann::json& state,
                                 const std::string& prefix) const {
  const int n = static_cast<int>(order_.size());
  Mat obs(n > 0 ? history_.at(order_.front()).obs.size() : 0, n);
  Mat act(act_space_.flat_dim(), n);
  nlohmann::json ids = nlohmann::json::array(), pending = nlohmann::json::array();
  for (int k = 0; k < n; ++k) {
    const Pair& p = history_.at(order_[k]);
    obs.col(k) = p.obs;
    act.col(k) = p.action;
    ids.push_back({order_[k].episode, order_[k].step});
  }
  for (const FeedbackEvent& e : pending_) pending.push_back(to_json(e));
  tensors[prefix + "history_obs"] = Tensor::from_matrix(obs);
  tensors[prefix + "history_act"] = Tensor::from_matrix(act);
  state = {{"offset", offset_},  {"max_episode", max_episode_},
           {"shown", shown_},    {"last_press", last_press_},
           {"counts", counts_},  {"history", ids},
           {"pending", pending}, {"source", source_.save_state()}};
}

void FeedbackChannel::load_state(const TensorMap& tensors, const nlohmann::json& state,
                                 const std::string& prefix, const std::string& source) {
  try {
    offset_ = state.at("offset").get<int>();
    max_episode_ = state.at("max_episode").get<int>();
    shown_ = state.at("shown").get<int64_t>();
    last_press_ = state.at("last_press").get<int64_t>();
    counts_ = state.at("counts").get<FeedbackCounts>();
    const nlohmann::json& ids = state.at("history");
    const Mat obs = tensor_at(tensors, prefix + "history_obs", source)
                        .to_matrix(source + ": " + prefix + "history_obs");
    const Mat act = tensor_at(tensors, prefix + "history_act", source)
                        .to_matrix(source + ": " + prefix + "history_act");
    if (obs.cols() != static_cast<Eigen::Index>(ids.size()) || act.cols() != obs.cols() ||
        act.rows() != act_space_.flat_dim())
      throw IoError(fmt::format("{}: {}history: {} steps, {} observations, {} actions of {}",
                                source, prefix, ids.size(), obs.cols(), act.cols(), act.rows()));
    history_.clear();
    order_.clear();
    for (size_t k = 0; k < ids.size(); ++k) {
      const StepId id{ids[k].at(0).get<int>(), ids[k].at(1).get<int>()};
      history_[id] =
          Pair{obs.col(static_cast<Eigen::Index>(k)), act.col(static_cast<Eigen::Index>(k))};
      order_.push_back(id);
    }
    pending_.clear();
    for (const auto& e : state.at("pending"))
      pending_.push_back(feedback_event_from_json(e, source));
    source_.load_state(state.at("source"), source);
  } catch (const nlohmann::json::exception& e) {
    throw IoError(fmt::format("{}: malformed feedback channel state ({})", source, e.what()));
  }
}

}  // namespace gairl
