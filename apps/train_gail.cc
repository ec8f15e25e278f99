// Registers the TRPO, GAIL and BC trainers with `gairl train` (object files under apps/ are always
// linked, so these registrars run).
#include "gairl/imitation/gail_train.h"
#include "gairl/rl/trainers.h"
#include "gairl/rl/trpo_train.h"

namespace {
const gairl::TrainerRegistrar kTrpo("trpo", "TRPO on the true reward (GAIL's generator alone)",
                                    gairl::train_trpo);
const gairl::TrainerRegistrar kGail("gail",
                                    "GAIL: TRPO generator against a discriminator, from --demos",
                                    gairl::train_gail);
const gairl::TrainerRegistrar kBc("bc", "behavioural cloning on --demos", gairl::train_bc);
}  // namespace
