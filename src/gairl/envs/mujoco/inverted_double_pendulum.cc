// InvertedDoublePendulum-v4: balance two poles on a cart (Gymnasium's v4 observation, reward and
// termination; facts in shared/reference/environments.md section 5).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "gairl/core/error.h"
#include "gairl/envs/factories.h"
#include "gairl/envs/mujoco/mujoco_env.h"
#include "gairl/envs/options.h"

namespace gairl {
namespace {

constexpr const char* kIdpId = "InvertedDoublePendulum-v4";

struct InvertedDoublePendulumConfig {
  // Half-width of the uniform qpos noise and standard deviation of the normal qvel noise at reset
  // (v4 hard-codes 0.1; the option is v5's reset_noise_scale).
  double reset_noise_scale = 0.1;
};

class InvertedDoublePendulum final : public MujocoEnv {
 public:
  explicit InvertedDoublePendulum(const InvertedDoublePendulumConfig& config)
      : MujocoEnv({kIdpId, 1000, 9100.0}, load_mujoco_model("mujoco/inverted_double_pendulum.xml"),
                  /*frame_skip=*/5, /*obs_dim=*/11,
                  // The floor is 3 m below the rail; show it and the upright poles (tip at 1.2).
                  SceneView{/*track_body=*/1, /*half_width=*/3.75f, /*zmin=*/-3.2f, /*zmax=*/1.8f}),
        config_(config),
        tip_(mj_name2id(model(), mjOBJ_SITE, "tip")) {
    if (tip_ < 0) throw IoError("mujoco/inverted_double_pendulum.xml: site 'tip' is missing");
  }

 protected:
  Vec reset_impl() override {
    // Gymnasium draws all qpos noise (uniform) first, then all qvel noise (standard normal).
    const double s = config_.reset_noise_scale;
    VecD q = init_qpos();
    for (int i = 0; i < q.size(); ++i) q(i) += rng().uniform(-s, s);
    VecD v(model()->nv);
    for (int i = 0; i < v.size(); ++i) v(i) = s * rng().normal();
    set_state(q, v);
    return observation();
  }

  StepResult step_impl(const Action& action) override {
    do_simulation(action.values);
    StepResult r;
    r.obs = observation();
    // The tip position is that of the last sub-step's stage (no mj_forward after mj_step), as in
    // Gymnasium.
    const mjtNum* tip = data()->site_xpos + 3 * tip_;
    const double x = tip[0], y = tip[2];
    const double dist_penalty = 0.01 * x * x + (y - 2) * (y - 2);
    const double v1 = qvel()[1], v2 = qvel()[2];  // raw, unclipped
    const double vel_penalty = 1e-3 * v1 * v1 + 5e-3 * v2 * v2;
    // v4 pays the alive bonus of 10 even on the terminating step.
    r.reward = 10.0 - dist_penalty - vel_penalty;
    r.terminated = y <= 1;
    return r;
  }

  // [x, sin(θ1), sin(θ2), cos(θ1), cos(θ2), clip(qvel, ±10) (3), clip(qfrc_constraint, ±10) (3)].
  VecD observe() const override {
    const mjtNum* q = qpos();
    VecD o(11);
    o(0) = q[0];
    o(1) = std::sin(q[1]);
    o(2) = std::sin(q[2]);
    o(3) = std::cos(q[1]);
    o(4) = std::cos(q[2]);
    for (int i = 0; i < 3; ++i) o(5 + i) = std::clamp(qvel()[i], -10.0, 10.0);
    for (int i = 0; i < 3; ++i) o(8 + i) = std::clamp(data()->qfrc_constraint[i], -10.0, 10.0);
    return o;
  }

 private:
  InvertedDoublePendulumConfig config_;
  int tip_;
};

}  // namespace

std::unique_ptr<Env> make_inverted_double_pendulum(const nlohmann::json& options) {
  check_options(kIdpId, options, {"reset_noise_scale"});
  InvertedDoublePendulumConfig c;
  c.reset_noise_scale =
      number_option(kIdpId, options, "reset_noise_scale", c.reset_noise_scale, 0, 1e3);
  return std::make_unique<InvertedDoublePendulum>(c);
}

}  // namespace gairl
