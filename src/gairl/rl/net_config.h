// The network-shape setting shared by the learners' configs: hidden widths and activation, turned
// into an MlpConfig once the input and output sizes are known.
#pragma once

#include <string>
#include <vector>

#include "gairl/core/setting_limits.h"
#include "gairl/nn/mlp.h"

namespace gairl {

struct SettingsContext;

struct NetConfig {
  std::vector<int> hidden = {100, 100};  // hidden widths (paper: two layers of 100 units)
  Activation activation = Activation::kTanh;  // hidden: "tanh" (paper), "relu" (SB3's default)

  template <class V>
  void visit(V& v) {
    v("hidden", hidden, limits::kWidth);
    v("activation", activation);
  }
  void validate(const SettingsContext& c) const;

  // {in, hidden…, out} with this activation between layers; `output` after the last layer.
  MlpConfig mlp(int in, int out, Activation output = Activation::kIdentity) const;
};

}  // namespace gairl
