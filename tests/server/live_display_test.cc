// Tests for server/live_display.h: the hand-over between the session-paced learner, the display
// thread and the presses (run under ThreadSanitizer by `make test-tsan`), and H's agreement.
#include "gairl/server/live_display.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <set>
#include <thread>

#include "gairl/core/error.h"
#include "gairl/core/rng.h"
#include "gairl/envs/registry.h"
#include "gairl/imitation/discriminator.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

struct LiveDisplayFixture {
  fs::path dir;
  LiveSession session;
  std::shared_ptr<WebFeedbackSource> source;

  explicit LiveDisplayFixture(const std::string& name)
      : dir(fs::path(::testing::TempDir()) /
            ("gairl-display-" + std::to_string(::getpid()) + "-" + name)),
        session(config()) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    FeedbackLogHeader h;
    h.run = "run-0";
    h.env = "CartPole-v1";
    h.scale = 2;
    source = std::make_shared<WebFeedbackSource>("run-0", "CartPole-v1",
                                                 CreditConfig{CreditMode::kShown},
                                                 FeedbackLog::create(dir / "web.jsonl", h));
    session.begin_run(source, dir.string());
  }
  ~LiveDisplayFixture() { fs::remove_all(dir); }
  static LiveSessionConfig config() {
    LiveSessionConfig c;
    c.env = "CartPole-v1";
    c.fps = 500;
    c.pace = "session";
    c.ring = 100000;
    c.plan = SessionPlan{0.01, 0.5, {100'000, 100'000}};  // the learner is never ahead
    return c;
  }
};

// One Adam step of D on random CartPole pairs (the learner's D changes between hand-overs).
void display_test_train_d(Discriminator& d, Rng& rng) {
  Mat obs(4, 16), act = Mat::Zero(2, 16), exp_obs(4, 16), exp_act = Mat::Zero(2, 16);
  for (int j = 0; j < 16; ++j) {
    for (int i = 0; i < 4; ++i) {
      obs(i, j) = static_cast<float>(rng.normal());
      exp_obs(i, j) = static_cast<float>(rng.normal(0.5));
    }
    act(rng.integer(2), j) = 1;
    exp_act(rng.integer(2), j) = 1;
  }
  d.update(obs, act, exp_obs, exp_act);
}

// The learner hands over 30 policies (policy v always pushes the cart the way v % 2 says), H
// after each training on the pressed pairs and D after each of its updates, while the display
// shows and another thread presses: every shown step's action is its frame's policy's, the
// frames' policy versions only grow and cover several, every press names a display step the run
// resolves to its shown pair, H learns from them (its prediction on the pressed pairs turns to
// their sign: −2 presses), and the frames carry the learner's reward c_gail + α₁·H for the shown
// step once D and H came (the last frames: by the last D and H).
TEST(LiveDisplayHandOver, LearnerDisplayAndPressesAtOnce) {
  LiveDisplayFixture f("handover");
  const GairlRunConfig cfg = default_gairl_config();
  std::unique_ptr<Env> probe = make_env(cfg.env);
  HumanRewardNet h(probe->observation_space(), probe->action_space(), 2, cfg.hrn, 7);
  LabelledPairs buffer = h.make_buffer();
  Rng rng(5);
  Discriminator d(probe->observation_space(), probe->action_space(), cfg.gail.discriminator, rng);
  LiveDisplay display(f.session, cfg);
  display.start();
  std::atomic<bool> pressing{true};
  std::atomic<int> presses{0};
  std::thread presser([&] {
    while (pressing) {
      const int64_t frame = f.source->frames_shown() - 1;
      if (frame >= 0) {
        f.session.feedback({{"value", -2}, {"step_id", frame}, {"client_time", 1.0}});
        ++presses;
      }
      std::this_thread::sleep_for(2ms);
    }
  });
  int64_t resolved = 0, unresolved = 0;
  for (int v = 1; v <= 30; ++v) {
    const int side = v % 2;
    display.hand_policy(
        LivePolicy{"part1", [side](const Vec&) { return Action::discrete(side); }, v});
    for (int k = 0; k < 40; ++k) {
      f.session.learner_step(1);
      display.check();
    }
    for (const FeedbackEvent& e : f.source->take_feedback()) {
      if (const auto p = f.source->shown_pair(e.step_id())) {
        buffer.add(p->obs, p->action, e.value, e.weight);
        ++resolved;
      } else {
        ++unresolved;
      }
    }
    if (buffer.size() > 0) {
      h.train(buffer, 20);
      display.hand_h(h);
    }
    display_test_train_d(d, rng);
    display.hand_d(d);
    std::this_thread::sleep_for(10ms);
  }
  pressing = false;
  presser.join();
  display.finish();
  EXPECT_EQ(display.policy_version(), 30);
  EXPECT_GT(display.h_version(), 0);
  EXPECT_GT(presses.load(), 20);
  EXPECT_GT(resolved, 20);
  EXPECT_EQ(unresolved, 0);
  const auto agree = h_agreement(h, f.source->recent_presses());
  ASSERT_TRUE(agree);
  EXPECT_EQ(agree->second, static_cast<int>(WebFeedbackSource::kRecentPresses));
  EXPECT_GE(agree->first, 0.9) << "H learnt the −2 presses on the shown pairs";

  int64_t cursor = 0, last_version = 0, frames = 0, rewarded = 0;
  bool closed = false;
  std::set<int64_t> versions;
  nlohmann::json last;
  for (const std::string& m : f.session.wait_messages(cursor, 0ms, closed)) {
    if (m.rfind("event: frame\n", 0) != 0) continue;
    const auto j = nlohmann::json::parse(m.substr(m.find("data: ") + 6));
    last = j;
    rewarded += j.at("gairl_reward").is_number();
    const int64_t v = j.at("policy").get<int64_t>();
    EXPECT_GE(v, last_version);
    last_version = v;
    versions.insert(v);
    EXPECT_GE(j.at("episode").get<int>(), kDisplayEpisodeBase);
    EXPECT_EQ(j.at("display_episode").get<int>(), j.at("episode").get<int>() - kDisplayEpisodeBase);
    EXPECT_EQ(j.at("part").get<int>(), 1);
    const auto pair = f.source->shown_pair({j.at("episode").get<int>(), j.at("step").get<int>()});
    if (!pair) continue;  // older than the pairs kept
    ASSERT_EQ(pair->action.size(), 2);
    EXPECT_EQ(pair->action[v % 2], 1.0f) << "frame " << j.at("id") << " of policy " << v;
    ++frames;
  }
  EXPECT_GT(frames, 50);
  EXPECT_GE(versions.size(), 5u);
  EXPECT_GT(rewarded, 50) << "frames carry c_gairl once D and H were handed over";
  const auto pair =
      f.source->shown_pair({last.at("episode").get<int>(), last.at("step").get<int>()});
  ASSERT_TRUE(pair);
  Mat o = pair->obs, a = pair->action;
  Vec c_gail, h_out;
  d.c_gail(o, a, c_gail);
  h.predict(o, a, h_out);
  EXPECT_FLOAT_EQ(static_cast<float>(last.at("gairl_reward").get<double>()),
                  c_gail[0] + static_cast<float>(cfg.alpha1) * h_out[0]);
}

// h_agreement: H's weighted mean over a press's pairs against the press's sign.
TEST(LiveDisplayHandOver, AgreementIsTheShareOfPressesWhoseSignHShares) {
  const GairlRunConfig cfg = default_gairl_config();
  std::unique_ptr<Env> probe = make_env(cfg.env);
  const HumanRewardNet h(probe->observation_space(), probe->action_space(), 2, cfg.hrn, 7);
  const Vec obs = Vec::Zero(4);
  Vec act(2);
  act << 1, 0;
  Mat o = obs, a = act;
  Vec out;
  h.predict(o, a, out);
  const double sign = out[0] > 0 ? 1 : -1;
  std::vector<WebFeedbackSource::RecentPress> presses = {{sign, {{ShownPair{obs, act}, 1.0}}},
                                                         {-sign, {{ShownPair{obs, act}, 1.0}}},
                                                         {sign, {{ShownPair{obs, act}, 0.5}}},
                                                         {sign, {}}};  // no pair: not counted
  const auto r = h_agreement(h, presses);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->second, 3);
  EXPECT_DOUBLE_EQ(r->first, 2.0 / 3.0);
  EXPECT_FALSE(h_agreement(h, {}));
}

}  // namespace
}  // namespace gairl
