// Registers the TRPO, GAIL and BC trainers with `gairl train` (object files under apps/ are always
// linked, so this initialiser runs).
#include "gairl/imitation/gail_train.h"

namespace {
const bool kImitationTrainersRegistered = (gairl::register_imitation_trainers(), true);
}  // namespace
