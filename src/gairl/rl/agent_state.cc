// Network parameters as checkpoint tensors.
#include "gairl/rl/agent_state.h"

namespace gairl {

void save_net(TensorMap& t, const std::string& name, const Mlp& net) {
  t[name] = Tensor::f32({net.num_params()}, net.params().data());
}

void load_net(const TensorMap& t, const std::string& name, Mlp& net, const std::string& source) {
  auto it = t.find(name);
  if (it == t.end()) throw IoError(fmt::format("{}: tensor '{}' is missing", source, name));
  it->second.expect(DType::kF32, {net.num_params()},
                    fmt::format("{}: {} ({})", source, name, net.describe()));
  net.set_params(it->second.to_vec());
}

void save_rms(TensorMap& t, const std::string& name, const RunningMeanStd& rms) {
  t[name + "/mean"] = Tensor::from_vec(VecD(rms.mean64()));
  t[name + "/var"] = Tensor::from_vec(VecD(rms.var()));
  const double count = rms.count();
  t[name + "/count"] = Tensor::f64({1}, &count);
}

std::vector<float> replay_unfinished_episode(Env& env, const std::string& episode_rng_state,
                                             const Tensor& actions, const std::string& name,
                                             const std::string& steps_name, int64_t expected_steps,
                                             const Vec& saved_obs, const std::string& source) {
  const Space& space = env.action_space();
  const int dim = space.flat_dim();
  if (actions.shape.size() != 2 || actions.shape[1] != dim)
    throw IoError(
        fmt::format("{}: {} is {}, expected [steps, {}]", source, name, actions.describe(), dim));
  if (actions.shape[0] != expected_steps)
    throw IoError(fmt::format("{}: {} {} but {} holds {} actions", source, steps_name,
                              expected_steps, name, actions.shape[0]));
  const std::vector<float> flat = actions.to_f32(source + ": " + name);
  env.rng().set_state(episode_rng_state);
  Vec obs = env.reset();
  for (int64_t k = 0; k < expected_steps; ++k) {
    StepResult r = env.step(space.decode(flat.data() + k * dim));
    if (r.terminated || r.truncated)
      throw InvalidState(fmt::format("{}: replaying the unfinished episode ended it after {} steps",
                                     source, k + 1));
    obs = std::move(r.obs);
  }
  if (saved_obs.size() != obs.size() || saved_obs != obs)
    throw InvalidState(fmt::format(
        "{}: replaying the unfinished episode of {} did not reproduce the saved observation "
        "(the environment is not deterministic, or the checkpoint is from another build)",
        source, env.id()));
  return flat;
}

void load_rms(const TensorMap& t, const std::string& name, RunningMeanStd& rms,
              const std::string& source) {
  const int64_t dim = rms.dim();
  auto read = [&](const std::string& part, int64_t n) {
    const Tensor& x = tensor_at(t, name + "/" + part, source);
    x.expect(DType::kF64, {n}, fmt::format("{}: {}/{}", source, name, part));
    return x.to_f64();
  };
  const std::vector<double> mean = read("mean", dim), var = read("var", dim);
  const double count = read("count", 1)[0];
  rms.set_moments(Eigen::Map<const Eigen::VectorXd>(mean.data(), dim),
                  Eigen::Map<const Eigen::VectorXd>(var.data(), dim), count);
}

}  // namespace gairl
