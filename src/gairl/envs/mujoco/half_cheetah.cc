// HalfCheetah-v4: run forward as fast as possible (Gymnasium's v4 observation and reward, never
// terminates; facts in shared/reference/environments.md section 7).
#include <fmt/format.h>

#include "gairl/envs/factories.h"
#include "gairl/envs/mujoco/mujoco_env.h"
#include "gairl/envs/options.h"

namespace gairl {
namespace {

constexpr const char* kCheetahId = "HalfCheetah-v4";

// Gymnasium HalfCheetah-v4's constructor arguments, with its defaults.
struct HalfCheetahConfig {
  double forward_reward_weight = 1.0;  // reward per m/s of forward (x) velocity
  double ctrl_cost_weight = 0.1;       // cost per unit of Σ action² (raw, unclipped action)
  // Half-width of the uniform qpos noise and standard deviation of the normal qvel noise.
  double reset_noise_scale = 0.1;
  bool exclude_current_positions_from_observation = true;  // drop qpos[0] (x) from the observation
};

class HalfCheetah final : public MujocoEnv {
 public:
  explicit HalfCheetah(const HalfCheetahConfig& config)
      : MujocoEnv({kCheetahId, 1000, 4800.0}, load_mujoco_model("mujoco/half_cheetah.xml"),
                  /*frame_skip=*/5, config.exclude_current_positions_from_observation ? 17 : 18,
                  SceneView{/*track_body=*/1, /*half_width=*/1.8f, /*zmin=*/-0.4f, /*zmax=*/2.0f}),
        config_(config) {}

 protected:
  Vec reset_impl() override {
    const double s = config_.reset_noise_scale;
    VecD q = init_qpos();
    for (int i = 0; i < q.size(); ++i) q(i) += rng().uniform(-s, s);
    VecD v(model()->nv);
    for (int i = 0; i < v.size(); ++i) v(i) = s * rng().normal();
    set_state(q, v);
    return observation();
  }

  StepResult step_impl(const Action& action) override {
    const double x_before = qpos()[0];
    do_simulation(action.values);
    const double x_velocity = (qpos()[0] - x_before) / dt();
    const double ctrl_cost = config_.ctrl_cost_weight * action.values.cast<double>().squaredNorm();
    StepResult r;
    r.obs = observation();
    r.reward = config_.forward_reward_weight * x_velocity - ctrl_cost;
    r.terminated = false;  // only the 1000-step time limit ends an episode
    return r;
  }

  // [qpos[0] if not excluded, qpos[1:], qvel] — no velocity clipping in HalfCheetah.
  VecD observe() const override {
    const int nq = model()->nq, nv = model()->nv;
    const int skip = config_.exclude_current_positions_from_observation ? 1 : 0;
    VecD o(nq - skip + nv);
    int k = 0;
    for (int i = skip; i < nq; ++i) o(k++) = qpos()[i];
    for (int i = 0; i < nv; ++i) o(k++) = qvel()[i];
    return o;
  }

 private:
  HalfCheetahConfig config_;
};

}  // namespace

std::unique_ptr<Env> make_half_cheetah(const nlohmann::json& options) {
  check_options(kCheetahId, options,
                {"forward_reward_weight", "ctrl_cost_weight", "reset_noise_scale",
                 "exclude_current_positions_from_observation"});
  HalfCheetahConfig c;
  c.forward_reward_weight = number_option(kCheetahId, options, "forward_reward_weight",
                                          c.forward_reward_weight, -1e6, 1e6);
  c.ctrl_cost_weight =
      number_option(kCheetahId, options, "ctrl_cost_weight", c.ctrl_cost_weight, -1e6, 1e6);
  c.reset_noise_scale =
      number_option(kCheetahId, options, "reset_noise_scale", c.reset_noise_scale, 0, 1e3);
  c.exclude_current_positions_from_observation =
      bool_option(kCheetahId, options, "exclude_current_positions_from_observation",
                  c.exclude_current_positions_from_observation);
  return std::make_unique<HalfCheetah>(c);
}

}  // namespace gairl
