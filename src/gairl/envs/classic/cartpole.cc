// CartPole-v1 dynamics, reset, replay start and drawing (reference environments.md §1).
#include "gairl/envs/classic/cartpole.h"

#include <cfloat>
#include <cmath>

#include "gairl/envs/factories.h"
#include "gairl/envs/options.h"

// Gymnasium computes in plain float64 (NumPy/Python), one rounding per operation; a fused
// multiply-add would round differently, so contraction is off for the dynamics in this file.
#pragma GCC optimize("fp-contract=off")

namespace gairl {
namespace {

EnvSpec cartpole_spec() { return {"CartPole-v1", 500, 475.0}; }

// Gymnasium 0.29.1 bounds its observation with float32-max for the velocities (later versions
// use inf).
Space cartpole_observation_space() {
  Vec high(4);
  high << static_cast<float>(2 * CartPole::kXThreshold), FLT_MAX,
      static_cast<float>(2 * CartPole::kThetaThreshold), FLT_MAX;
  return Space::box(-high, high);
}

}  // namespace

CartPole::CartPole() : Env(cartpole_spec(), cartpole_observation_space(), Space::discrete(2)) {}

Vec CartPole::observation() const {
  Vec obs(4);
  for (int i = 0; i < 4; ++i) obs(i) = static_cast<float>(state_[i]);
  return obs;
}

Vec CartPole::reset_impl() {
  for (double& s : state_) s = rng().uniform(-kResetBound, kResetBound);
  return observation();
}

Vec CartPole::reset_replay_impl(const nlohmann::json& episode) {
  const VecD s =
      episode_vector(episode, "initial_state", 4, "CartPole-v1 state [x, x_dot, theta, theta_dot]");
  for (int i = 0; i < 4; ++i) state_[i] = s(i);
  return observation();
}

StepResult CartPole::step_impl(const Action& action) {
  auto [x, x_dot, theta, theta_dot] = state_;
  const double force = action.index == 1 ? kForceMag : -kForceMag;
  const double costheta = std::cos(theta);
  const double sintheta = std::sin(theta);
  // Florian's corrected cart-pole equations (reference §1.4), in Gymnasium's operation order.
  const double temp = (force + kPoleMassLength * (theta_dot * theta_dot) * sintheta) / kTotalMass;
  const double thetaacc = (kGravity * sintheta - costheta * temp) /
                          (kLength * (4.0 / 3.0 - kMassPole * (costheta * costheta) / kTotalMass));
  const double xacc = temp - kPoleMassLength * thetaacc * costheta / kTotalMass;
  // Explicit Euler: positions advance with the old velocities.
  x = x + kTau * x_dot;
  x_dot = x_dot + kTau * xacc;
  theta = theta + kTau * theta_dot;
  theta_dot = theta_dot + kTau * thetaacc;
  state_ = {x, x_dot, theta, theta_dot};

  StepResult r;
  r.obs = observation();
  r.terminated =
      x < -kXThreshold || x > kXThreshold || theta < -kThetaThreshold || theta > kThetaThreshold;
  r.reward = 1.0;  // also on the terminating step
  return r;
}

Scene CartPole::scene() const {
  // Gymnasium's 600×400 px frame at 125 px/m (§1.8), in metres with the track at y = 0: the view
  // is 4.8 m wide and 3.2 m high, the track 100 px (0.8 m) above the bottom edge.
  constexpr float kPx = 1.f / 125.f;  // metres per Gymnasium pixel
  Scene s;
  s.xmin = -static_cast<float>(kXThreshold);
  s.xmax = static_cast<float>(kXThreshold);
  s.ymin = -100 * kPx;
  s.ymax = 300 * kPx;
  s.background = {1, 1, 1, 1};

  s.line({{s.xmin, 0.f}, {s.xmax, 0.f}}, kPx, rgb(0, 0, 0), "track");

  const float cx = static_cast<float>(state_[0]);
  const float half_w = 25 * kPx, half_h = 15 * kPx;
  s.polygon({{cx - half_w, -half_h},
             {cx + half_w, -half_h},
             {cx + half_w, half_h},
             {cx - half_w, half_h}},
            rgb(0, 0, 0), "cart");

  // The pole is the rectangle u ∈ [−5, 5] px, w ∈ [−5, 125 − 5] px in its own frame, rotated so
  // that its tip lies at x + L·sin θ, about the axle 7.5 px above the cart's centre line.
  const float ax = cx, ay = 7.5f * kPx;
  const float c = static_cast<float>(std::cos(state_[2])),
              sn = static_cast<float>(std::sin(state_[2]));
  auto pole_point = [&](float u, float w) -> std::array<float, 2> {
    return {ax + u * c + w * sn, ay - u * sn + w * c};
  };
  const float pu = 5 * kPx, pw0 = -5 * kPx, pw1 = (125 - 5) * kPx;
  s.polygon({pole_point(-pu, pw0), pole_point(pu, pw0), pole_point(pu, pw1), pole_point(-pu, pw1)},
            rgb(202, 152, 101), "pole");
  s.circle({ax, ay}, 5 * kPx, rgb(129, 132, 203), "axle");
  return s;
}

std::unique_ptr<Env> make_cartpole(const nlohmann::json& options) {
  check_options("CartPole-v1", options, {});
  return std::make_unique<CartPole>();
}

}  // namespace gairl
