// NetConfig checks and conversion.
#include "gairl/rl/net_config.h"

#include "gairl/core/error.h"
#include "gairl/core/settings.h"

namespace gairl {

void NetConfig::validate(const SettingsContext& c) const {
  for (int h : hidden) c.require(h >= 1, "hidden", "a list of widths >= 1", hidden);
}

MlpConfig NetConfig::mlp(int in, int out, Activation output) const {
  MlpConfig m;
  m.sizes.push_back(in);
  m.sizes.insert(m.sizes.end(), hidden.begin(), hidden.end());
  m.sizes.push_back(out);
  m.hidden = activation;
  m.output = output;
  return m;
}

}  // namespace gairl
