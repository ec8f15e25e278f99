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

}  // namespace gairl
