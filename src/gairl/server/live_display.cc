// LiveDisplay: the session-paced display thread and the learner's hand-over to it.
#include "gairl/server/live_display.h"

#include <cmath>
#include <limits>

#include "gairl/core/streams.h"
#include "gairl/envs/registry.h"
#include "gairl/pipeline/part2.h"
#include "gairl/pipeline/rewards.h"
#include "gairl/server/part_texts.h"

namespace gairl {

std::optional<std::pair<double, int>> h_agreement(
    const HumanRewardNet& h, const std::vector<WebFeedbackSource::RecentPress>& presses) {
  int agree = 0, n = 0;
  for (const WebFeedbackSource::RecentPress& p : presses) {
    if (p.pairs.empty()) continue;
    Mat obs(p.pairs[0].first.obs.size(), static_cast<Eigen::Index>(p.pairs.size()));
    Mat act(p.pairs[0].first.action.size(), obs.cols());
    for (size_t k = 0; k < p.pairs.size(); ++k) {
      obs.col(static_cast<Eigen::Index>(k)) = p.pairs[k].first.obs;
      act.col(static_cast<Eigen::Index>(k)) = p.pairs[k].first.action;
    }
    Vec out;
    h.predict(obs, act, out);
    double sum = 0, weights = 0;
    for (size_t k = 0; k < p.pairs.size(); ++k) {
      sum += p.pairs[k].second * out[static_cast<Eigen::Index>(k)];
      weights += p.pairs[k].second;
    }
    const double mean = weights > 0 ? sum / weights : 0;
    ++n;
    if ((mean > 0 && p.value > 0) || (mean < 0 && p.value < 0)) ++agree;
  }
  if (n == 0) return std::nullopt;
  return std::make_pair(static_cast<double>(agree) / n, n);
}

LiveDisplay::LiveDisplay(LiveSession& session, const GairlRunConfig& config)
    : session_(session), config_(config) {}

LiveDisplay::~LiveDisplay() {
  try {
    finish();
  } catch (...) {  // the run's own error is the one reported
  }
}

void LiveDisplay::attach(GairlRunOptions& o, const WebFeedbackSource& source) {
  o.on_step = [this](const LiveStep& s) {
    check();
    session_.learner_step(part_of_phase(s.phase));
  };
  o.on_policy = [this](const LivePolicy& p) { hand_policy(p); };
  o.on_d = [this](const Discriminator& d) { hand_d(d); };
  o.on_h = [this, &source](const HumanRewardNet& h) {
    hand_h(h);
    if (const auto a = h_agreement(h, source.recent_presses()))
      session_.set_h_agree(a->first, a->second);
  };
}

void LiveDisplay::start() {
  thread_ = std::thread([this] { run(); });
}

void LiveDisplay::hand_policy(const LivePolicy& p) {
  auto act = std::make_shared<const ActFn>(p.act);
  std::lock_guard lk(mu_);
  snap_.act = std::move(act);
  snap_.part = part_of_phase(p.phase);
  ++snap_.version;
  cv_.notify_all();
}

void LiveDisplay::hand_h(const HumanRewardNet& h) {
  auto copy = std::make_shared<const HumanRewardNet>(h);
  std::lock_guard lk(mu_);
  snap_.h = std::move(copy);
  ++h_version_;
}

void LiveDisplay::hand_d(const Discriminator& d) {
  auto copy = std::make_shared<const Discriminator>(d);
  std::lock_guard lk(mu_);
  snap_.d = std::move(copy);
}

int64_t LiveDisplay::policy_version() const {
  std::lock_guard lk(mu_);
  return snap_.version;
}

int64_t LiveDisplay::h_version() const {
  std::lock_guard lk(mu_);
  return h_version_;
}

void LiveDisplay::check() {
  if (!failed_) return;
  std::lock_guard lk(mu_);
  std::rethrow_exception(error_);
}

void LiveDisplay::finish() {
  {
    std::lock_guard lk(mu_);
    done_ = true;
  }
  cv_.notify_all();
  session_.close_display();
  if (thread_.joinable()) thread_.join();
  if (failed_) {
    failed_ = false;
    std::rethrow_exception(error_);
  }
}

std::optional<LiveDisplay::Snapshot> LiveDisplay::latest() {
  std::unique_lock lk(mu_);
  cv_.wait(lk, [&] { return done_ || snap_.act; });
  if (done_) return std::nullopt;
  return snap_;
}

void LiveDisplay::run() {
  try {
    std::unique_ptr<Env> env = make_env(config_.env);
    for (int ep = 0;; ++ep) {
      std::optional<Snapshot> snap = latest();
      if (!snap) return;
      play(*env, ep, std::move(*snap));
    }
  } catch (const SessionInterrupted&) {
    // reset or stop: the learner sees it too, at its next step
  } catch (...) {
    std::lock_guard lk(mu_);
    error_ = std::current_exception();
    failed_ = true;
  }
}

double LiveDisplay::display_gairl_reward(const Snapshot& snap, double alpha, const ShownPair& pair,
                                         const StepResult& r) {
  if (!snap.d || !snap.h) return std::numeric_limits<double>::quiet_NaN();
  const DiscriminatorReward c_gail(*snap.d);
  const HumanRewardModel h(*snap.h);
  return step_reward(GairlReward(c_gail, h, alpha), pair.obs, pair.action, r.obs, r.reward);
}

void LiveDisplay::play(Env& env, int episode, Snapshot snap) {
  const uint64_t seed = stream_seed(static_cast<uint64_t>(config_.seed), Stream::kLiveDisplay);
  Vec obs = env.reset(seed + static_cast<uint64_t>(episode));
  const int part = snap.part;
  for (int t = 0;; ++t) {
    const Action a = (*snap.act)(obs);
    const StepResult r = env.step(a);
    DisplayFrame f{ShownPair{obs, env.action_space().encode(a)},
                   snap.h ? snap.h->predict(obs, a) : std::numeric_limits<double>::quiet_NaN(),
                   part, snap.version, episode, r.obs};
    const double alpha = part == 2 ? config_.alpha : config_.alpha1;
    const LiveStep s{part == 2 ? "part2" : "part1",
                     kDisplayEpisodeBase + episode,
                     t,
                     env,
                     r.reward,
                     r.terminated,
                     r.truncated,
                     alpha,
                     display_gairl_reward(snap, alpha, f.pair, r)};
    if (!session_.show(s, &f)) return;  // finishing
    obs = r.obs;
    if (r.terminated || r.truncated) return;
    std::optional<Snapshot> next = latest();
    if (!next) return;
    if (next->part != part) return;  // Part 2's agent starts a new episode
    snap = std::move(*next);
  }
}

}  // namespace gairl
