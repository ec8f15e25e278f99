// MountainCar-v0 dynamics, rewards, reset, replay start and drawing (reference
// environments.md §2; the paper reward from GAIRL §V-A).
#include "gairl/envs/classic/mountain_car.h"

#include <algorithm>
#include <cmath>

#include "gairl/envs/factories.h"
#include "gairl/envs/options.h"

// Gymnasium computes in plain float64, one rounding per operation; a fused multiply-add would
// round differently, so contraction is off for the dynamics in this file.
#pragma GCC optimize("fp-contract=off")

namespace gairl {
namespace {

// The "solved" threshold −110 refers to Gymnasium's −1 reward; with the paper's reward there is
// no published threshold, so the spec carries none (0).
EnvSpec mountain_car_spec(MountainCar::Reward reward) {
  return {"MountainCar-v0", 200, reward == MountainCar::Reward::kGymnasium ? -110.0 : 0.0};
}

Space mountain_car_observation_space() {
  Vec low(2), high(2);
  low << static_cast<float>(MountainCar::kMinPosition), static_cast<float>(-MountainCar::kMaxSpeed);
  high << static_cast<float>(MountainCar::kMaxPosition), static_cast<float>(MountainCar::kMaxSpeed);
  return Space::box(low, high);
}

}  // namespace

MountainCar::MountainCar(Reward reward)
    : Env(mountain_car_spec(reward), mountain_car_observation_space(), Space::discrete(3)),
      reward_(reward) {}

double MountainCar::height(double position) { return std::sin(3 * position) * .45 + .55; }

Vec MountainCar::observation() const {
  Vec obs(2);
  obs << static_cast<float>(state_[0]), static_cast<float>(state_[1]);
  return obs;
}

Vec MountainCar::reset_impl() {
  state_ = {rng().uniform(kResetLow, kResetHigh), 0.0};
  return observation();
}

Vec MountainCar::reset_replay_impl(const nlohmann::json& episode) {
  const VecD s =
      episode_vector(episode, "initial_state", 2, "MountainCar-v0 state [position, velocity]");
  state_ = {s(0), s(1)};
  return observation();
}

StepResult MountainCar::step_impl(const Action& action) {
  auto [position, velocity] = state_;
  // Gymnasium adds the push and the slope term together, then to the velocity (§2.4).
  velocity += (action.index - 1) * kForce + std::cos(3 * position) * (-kGravity);
  velocity = std::clamp(velocity, -kMaxSpeed, kMaxSpeed);
  position += velocity;
  position = std::clamp(position, kMinPosition, kMaxPosition);
  if (position == kMinPosition && velocity < 0) velocity = 0;  // inelastic left wall
  state_ = {position, velocity};

  StepResult r;
  r.obs = observation();
  r.terminated = position >= kGoalPosition && velocity >= kGoalVelocity;
  r.reward = reward_ == Reward::kPaper ? std::abs(position - kPaperValley) : -1.0;
  return r;
}

Scene MountainCar::scene() const {
  // Gymnasium's 600×400 px frame spans the 1.8 position units of the track at 333.33 px/unit
  // (§2.8); here in track units, so the view is [−1.2, 0.6] × [0, 1.2].
  constexpr float kPx = 1.8f / 600.f;  // track units per Gymnasium pixel
  Scene s;
  s.xmin = static_cast<float>(kMinPosition);
  s.xmax = static_cast<float>(kMaxPosition);
  s.ymin = 0;
  s.ymax = 400 * kPx;
  s.background = {1, 1, 1, 1};

  std::vector<std::array<float, 2>> track;
  constexpr int kSamples = 100;
  for (int i = 0; i < kSamples; ++i) {
    const double x = kMinPosition + (kMaxPosition - kMinPosition) * i / (kSamples - 1);
    track.push_back({static_cast<float>(x), static_cast<float>(height(x))});
  }
  s.line(std::move(track), kPx, rgb(0, 0, 0), "track");

  // The flag: a 50 px pole with a yellow pennant at the goal position.
  const float fx = static_cast<float>(kGoalPosition);
  const float fy = static_cast<float>(height(kGoalPosition));
  s.line({{fx, fy}, {fx, fy + 50 * kPx}}, kPx, rgb(0, 0, 0), "flagpole");
  s.polygon({{fx, fy + 50 * kPx}, {fx, fy + 40 * kPx}, {fx + 25 * kPx, fy + 45 * kPx}},
            rgb(204, 204, 0), "flag");

  // The car: a 40×20 px body 10 px above the track, turned by cos(3p) radians (Gymnasium's
  // approximation of the slope angle, kept so frames look the same), wheels at (±10, 0) px.
  const double p = state_[0];
  const float angle = static_cast<float>(std::cos(3 * p));
  const float c = std::cos(angle), sn = std::sin(angle);
  const float ox = static_cast<float>(p), oy = 10 * kPx + static_cast<float>(height(p));
  auto place = [&](float u, float w) -> std::array<float, 2> {
    return {ox + u * c - w * sn, oy + u * sn + w * c};
  };
  const float l = -20 * kPx, r = 20 * kPx, t = 20 * kPx, b = 0;
  s.polygon({place(l, b), place(l, t), place(r, t), place(r, b)}, rgb(0, 0, 0), "car");
  const float wheel = 8 * kPx;  // int(20 / 2.5) px
  s.circle(place(10 * kPx, 0), wheel, rgb(128, 128, 128), "wheel_front");
  s.circle(place(-10 * kPx, 0), wheel, rgb(128, 128, 128), "wheel_rear");
  return s;
}

std::unique_ptr<Env> make_mountain_car(const nlohmann::json& options) {
  check_options("MountainCar-v0", options, {"reward"});
  const std::string reward =
      string_option("MountainCar-v0", options, "reward", "gymnasium", {"gymnasium", "paper"});
  return std::make_unique<MountainCar>(reward == "paper" ? MountainCar::Reward::kPaper
                                                         : MountainCar::Reward::kGymnasium);
}

}  // namespace gairl
