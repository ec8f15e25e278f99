// The simulated trainer: judge, maybe err, wait the reaction delay, press, attribute.
#include "gairl/feedback/simulated_trainer.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "gairl/core/error.h"
#include "gairl/feedback/outcome.h"

namespace gairl {

std::string to_string(Attribution a) { return a == Attribution::kJudged ? "judged" : "credit"; }

Attribution attribution_from_string(const std::string& s) {
  if (s == "judged") return Attribution::kJudged;
  if (s == "credit") return Attribution::kCredit;
  throw ConfigError(fmt::format(
      "simulated trainer: attribution must be \"judged\" or \"credit\" (got \"{}\")", s));
}

void SimulatedTrainerSettings::validate(const SettingsContext& c) const {
  c.require(feedback_probability >= 0 && feedback_probability <= 1, "feedback_probability",
            "in [0, 1]", feedback_probability);
  c.require(mistake_probability >= 0 && mistake_probability <= 1, "mistake_probability",
            "in [0, 1]", mistake_probability);
  c.require(min_delay >= 0 && min_delay <= max_delay, "min_delay", "in [0, max_delay]", min_delay);
  c.require(budget >= -1, "budget", ">= -1 (-1: unlimited)", budget);
  c.require(outcome_probability >= 0 && outcome_probability <= 1, "outcome_probability",
            "in [0, 1]", outcome_probability);
  c.require(part1_budget >= -1, "part1_budget", ">= -1 (-1: no limit of its own)", part1_budget);
  c.require(margin >= 0 || margin == -1, "margin", ">= 0 (or -1: the task's default)", margin);
}

void SimulatedTrainerConfig::validate(const SettingsContext& c) const {
  SimulatedTrainerSettings::validate(c);
  c.require(margin >= 0, "margin",
            ">= 0 (the task's default, -1, is resolved before: default_judgement_margin)", margin);
  if (attribution == Attribution::kCredit) gairl::validate(credit);
}

SimulatedTrainer::SimulatedTrainer(std::string env_id, std::shared_ptr<Oracle> oracle,
                                   SimulatedTrainerConfig config, uint64_t seed)
    : env_id_(std::move(env_id)),
      oracle_(std::move(oracle)),
      config_(config),
      scale_(feedback_scale(env_id_)),
      rng_(seed) {
  validate_settings(config_, SettingsContext{"simulated trainer", "", nullptr});
  check_outcome_rules(env_id_);
  if (!oracle_) throw ConfigError("simulated trainer: no oracle given");
}

void SimulatedTrainer::observe(const ShownStep& step) {
  if (!std::isfinite(step.shown_time) || step.shown_time < last_time_)
    throw InvalidState(
        fmt::format("simulated trainer: step {}/{} shown at {} s, before the previous step ({} s)",
                    step.episode, step.step, step.shown_time, last_time_));
  last_time_ = step.shown_time;
  ++stats_.observed;
  if (config_.attribution == Attribution::kCredit) shown_.push_back({step.id(), step.shown_time});

  const bool budget_left =
      (config_.budget < 0 || stats_.presses < config_.budget) &&
      (part_ != 1 || config_.part1_budget < 0 || stats_.presses < config_.part1_budget);
  if (budget_left) {
    StepOutcome outcome =
        config_.outcome_feedback ? step_outcome(env_id_, step) : StepOutcome::kNone;
    double value = 0;
    // An outcome is pressed with outcome_probability; a missed one gets no press. (No draw at
    // probability 1: the default keeps the random stream of the runs made before the knob.)
    const bool missed = outcome != StepOutcome::kNone && config_.outcome_probability < 1 &&
                        !rng_.bernoulli(config_.outcome_probability);
    if (missed) {
      outcome = StepOutcome::kNone;
    } else if (outcome == StepOutcome::kGoal) {
      value = scale_;
    } else if (outcome == StepOutcome::kFailure) {
      value = -scale_;
    } else if (rng_.bernoulli(config_.feedback_probability)) {
      bool good = oracle_->advantage(step.obs, step.action) >= -config_.margin;
      if (rng_.bernoulli(config_.mistake_probability)) {
        good = !good;
        ++stats_.mistakes;
      }
      value = good ? 1 : -1;
    }
    if (value != 0) {
      double delay = config_.delay == DelayKind::kUniform
                         ? rng_.uniform(config_.min_delay, config_.max_delay)
                         : 0.0;
      pending_.push_back({stats_.presses, value, step.id(), step.shown_time + delay});
      ++stats_.presses;
      if (value > 0) ++stats_.positive;
      if (value < 0) ++stats_.negative;
      if (outcome == StepOutcome::kGoal) ++stats_.goals;
      if (outcome == StepOutcome::kFailure) ++stats_.failures;
    }
  }

  // Hand over, in press order, every press whose time has come.
  std::vector<Press> due;
  auto split = std::stable_partition(pending_.begin(), pending_.end(),
                                     [&](const Press& p) { return p.time > step.shown_time; });
  due.assign(split, pending_.end());
  pending_.erase(split, pending_.end());
  std::sort(due.begin(), due.end(), [](const Press& a, const Press& b) {
    return a.time != b.time ? a.time < b.time : a.index < b.index;
  });
  for (const auto& p : due) deliver(p, step);

  // Forget display times that no pending or future press can be credited to: a step whose
  // successor appeared max_delay or more before every remaining press time gets no mass.
  if (config_.attribution == Attribution::kCredit) {
    double anchor = step.shown_time;
    for (const auto& p : pending_) anchor = std::min(anchor, p.time);
    while (shown_.size() >= 2 && shown_[1].time <= anchor - config_.credit.max_delay)
      shown_.pop_front();
  }
}

void SimulatedTrainer::deliver(const Press& p, const ShownStep& now) {
  FeedbackEvent e;
  e.run = now.run;
  e.value = p.value;
  e.source = FeedbackOrigin::kSimulated;
  e.time_given = p.time;
  e.time_received = now.shown_time;
  e.press = p.index;
  e.received_at = now.id();
  ++stats_.delivered;
  if (config_.attribution == Attribution::kJudged) {
    e.episode = p.judged.episode;
    e.step = p.judged.step;
    ready_.push_back(e);
    ++stats_.events;
    return;
  }
  CreditResult credit =
      assign_credit(std::vector<ShownTime>(shown_.begin(), shown_.end()), p.time, config_.credit);
  if (credit.weights.empty()) ++stats_.dropped;
  for (const auto& w : credit.weights) {
    e.episode = w.id.episode;
    e.step = w.id.step;
    e.weight = w.weight;
    ready_.push_back(e);
    ++stats_.events;
  }
}

std::vector<FeedbackEvent> SimulatedTrainer::take_feedback() {
  std::vector<FeedbackEvent> out;
  out.swap(ready_);
  return out;
}

nlohmann::json FeedbackSource::save_state() const {
  throw InvalidState("this feedback source cannot be checkpointed (a person's feedback)");
}

void FeedbackSource::load_state(const nlohmann::json&, const std::string& source) {
  throw InvalidState(fmt::format("{}: this feedback source cannot be resumed", source));
}

nlohmann::json SimulatedTrainer::save_state() const {
  nlohmann::json presses = nlohmann::json::array(), ready = nlohmann::json::array(),
                 shown = nlohmann::json::array();
  for (const Press& p : pending_)
    presses.push_back({p.index, p.value, p.judged.episode, p.judged.step, p.time});
  for (const FeedbackEvent& e : ready_) ready.push_back(to_json(e));
  for (const ShownTime& t : shown_) shown.push_back({t.id.episode, t.id.step, t.time});
  const SimulatedTrainerStats& c = stats_;
  return {{"format", "simulated-trainer"},
          {"env", env_id_},
          {"rng_state", rng_.state()},
          {"stats",
           {c.observed, c.presses, c.delivered, c.events, c.positive, c.negative, c.goals,
            c.failures, c.mistakes, c.dropped}},
          {"pending", presses},
          {"ready", ready},
          {"shown", shown},
          {"last_time", last_time_},
          {"part", part_}};
}

void SimulatedTrainer::load_state(const nlohmann::json& j, const std::string& source) {
  try {
    if (j.value("format", "") != "simulated-trainer" || j.at("env").get<std::string>() != env_id_)
      throw IoError(fmt::format("{}: not a simulated trainer's state for {}", source, env_id_));
    rng_.set_state(j.at("rng_state").get<std::string>());
    const auto c = j.at("stats").get<std::vector<int64_t>>();
    if (c.size() != 10)
      throw IoError(fmt::format("{}: simulated trainer stats: 10 counts", source));
    stats_ = {c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9]};
    pending_.clear();
    for (const auto& p : j.at("pending"))
      pending_.push_back(Press{p.at(0).get<int64_t>(), p.at(1).get<double>(),
                               StepId{p.at(2).get<int>(), p.at(3).get<int>()},
                               p.at(4).get<double>()});
    ready_.clear();
    for (const auto& e : j.at("ready")) ready_.push_back(feedback_event_from_json(e, source));
    shown_.clear();
    for (const auto& t : j.at("shown"))
      shown_.push_back(
          ShownTime{StepId{t.at(0).get<int>(), t.at(1).get<int>()}, t.at(2).get<double>()});
    last_time_ = j.at("last_time").get<double>();
    part_ = j.value("part", part_);  // states written before part1_budget existed: keep the part
  } catch (const nlohmann::json::exception& e) {
    throw IoError(fmt::format("{}: malformed simulated trainer state ({})", source, e.what()));
  }
}

}  // namespace gairl
