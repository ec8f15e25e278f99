// Hopper-v4: hop forward on one leg without falling (Gymnasium's v4 observation, reward and
// termination, with its constructor arguments as options; facts in
// shared/reference/environments.md section 6).
#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <utility>

#include "gairl/envs/factories.h"
#include "gairl/envs/mujoco/mujoco_env.h"
#include "gairl/envs/options.h"

namespace gairl {
namespace {

constexpr const char* kHopperId = "Hopper-v4";
constexpr double kInf = std::numeric_limits<double>::infinity();

// Gymnasium Hopper-v4's constructor arguments, with its defaults.
struct HopperConfig {
  double forward_reward_weight = 1.0;  // reward per m/s of forward (x) velocity
  double ctrl_cost_weight = 1e-3;      // cost per unit of Σ action² (raw, unclipped action)
  double healthy_reward = 1.0;         // paid every step while healthy or terminate_when_unhealthy
  bool terminate_when_unhealthy = true;  // end the episode when the hopper is not healthy
  // Healthy requires every value strictly inside its open interval:
  std::pair<double, double> healthy_state_range{-100.0, 100.0};  // qpos[2:] and all of qvel
  std::pair<double, double> healthy_z_range{0.7, kInf};          // torso height qpos[1], m
  std::pair<double, double> healthy_angle_range{-0.2, 0.2};      // torso pitch qpos[2], rad
  double reset_noise_scale = 5e-3;  // half-width of the uniform noise on qpos and qvel at reset
  bool exclude_current_positions_from_observation = true;  // drop qpos[0] (x) from the observation
};

bool inside(double v, const std::pair<double, double>& r) { return r.first < v && v < r.second; }

class Hopper final : public MujocoEnv {
 public:
  explicit Hopper(const HopperConfig& config)
      : MujocoEnv({kHopperId, 1000, 3800.0}, load_mujoco_model("mujoco/hopper.xml"),
                  /*frame_skip=*/4, config.exclude_current_positions_from_observation ? 11 : 12,
                  SceneView{/*track_body=*/1, /*half_width=*/1.5f, /*zmin=*/-0.2f, /*zmax=*/1.8f}),
        config_(config) {}

 protected:
  Vec reset_impl() override {
    const double s = config_.reset_noise_scale;
    VecD q = init_qpos();
    for (int i = 0; i < q.size(); ++i) q(i) += rng().uniform(-s, s);
    VecD v(model()->nv);
    for (int i = 0; i < v.size(); ++i) v(i) = rng().uniform(-s, s);
    set_state(q, v);
    return observation();
  }

  StepResult step_impl(const Action& action) override {
    const double x_before = qpos()[0];
    do_simulation(action.values);
    const double x_velocity = (qpos()[0] - x_before) / dt();
    const double ctrl_cost = config_.ctrl_cost_weight * action.values.cast<double>().squaredNorm();
    const double forward_reward = config_.forward_reward_weight * x_velocity;
    const bool healthy = is_healthy();
    // v4 pays the healthy reward on the terminating step too (v5 does not).
    const double healthy_reward =
        (healthy || config_.terminate_when_unhealthy) ? config_.healthy_reward : 0.0;
    StepResult r;
    r.obs = observation();
    r.reward = forward_reward + healthy_reward - ctrl_cost;
    r.terminated = config_.terminate_when_unhealthy && !healthy;
    return r;
  }

  // [qpos[0] if not excluded, qpos[1:], clip(qvel, ±10)].
  VecD observe() const override {
    const int nq = model()->nq, nv = model()->nv;
    const int skip = config_.exclude_current_positions_from_observation ? 1 : 0;
    VecD o(nq - skip + nv);
    int k = 0;
    for (int i = skip; i < nq; ++i) o(k++) = qpos()[i];
    for (int i = 0; i < nv; ++i) o(k++) = std::clamp(qvel()[i], -10.0, 10.0);
    return o;
  }

 private:
  // Uses the unclipped velocities (Gymnasium's state_vector()).
  bool is_healthy() const {
    for (int i = 2; i < model()->nq; ++i)
      if (!inside(qpos()[i], config_.healthy_state_range)) return false;
    for (int i = 0; i < model()->nv; ++i)
      if (!inside(qvel()[i], config_.healthy_state_range)) return false;
    return inside(qpos()[1], config_.healthy_z_range) &&
           inside(qpos()[2], config_.healthy_angle_range);
  }

  HopperConfig config_;
};

}  // namespace

std::unique_ptr<Env> make_hopper(const nlohmann::json& options) {
  check_options(
      kHopperId, options,
      {"forward_reward_weight", "ctrl_cost_weight", "healthy_reward", "terminate_when_unhealthy",
       "healthy_state_range", "healthy_z_range", "healthy_angle_range", "reset_noise_scale",
       "exclude_current_positions_from_observation"});
  HopperConfig c;
  c.forward_reward_weight = number_option(kHopperId, options, "forward_reward_weight",
                                          c.forward_reward_weight, -1e6, 1e6);
  c.ctrl_cost_weight =
      number_option(kHopperId, options, "ctrl_cost_weight", c.ctrl_cost_weight, -1e6, 1e6);
  c.healthy_reward =
      number_option(kHopperId, options, "healthy_reward", c.healthy_reward, -1e6, 1e6);
  c.terminate_when_unhealthy =
      bool_option(kHopperId, options, "terminate_when_unhealthy", c.terminate_when_unhealthy);
  c.healthy_state_range =
      range_option(kHopperId, options, "healthy_state_range", c.healthy_state_range);
  c.healthy_z_range = range_option(kHopperId, options, "healthy_z_range", c.healthy_z_range);
  c.healthy_angle_range =
      range_option(kHopperId, options, "healthy_angle_range", c.healthy_angle_range);
  c.reset_noise_scale =
      number_option(kHopperId, options, "reset_noise_scale", c.reset_noise_scale, 0, 1e3);
  c.exclude_current_positions_from_observation =
      bool_option(kHopperId, options, "exclude_current_positions_from_observation",
                  c.exclude_current_positions_from_observation);
  return std::make_unique<Hopper>(c);
}

}  // namespace gairl
