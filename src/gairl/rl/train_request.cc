// The request-to-settings steps every `gairl train` trainer shares.
#include "gairl/rl/train_request.h"

#include <fmt/format.h>

#include "gairl/core/error.h"

namespace gairl {

ConfigFile request_config_file(const TrainRequest& req) {
  ConfigFile doc;
  if (!req.config.empty()) doc = ConfigFile::load(req.config);
  doc.set_all(req.overrides);
  return doc;
}

void throw_no_environment(const std::string& file) {
  throw ConfigError(
      fmt::format("{}: no environment: give --env ID or env = \"ID\" in the file", file));
}

}  // namespace gairl
