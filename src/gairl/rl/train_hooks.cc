// This thread's training hooks.
#include "gairl/rl/train_hooks.h"

namespace gairl {
namespace {
thread_local const TrainHooks* current_train_hooks = nullptr;
}  // namespace

ScopedTrainHooks::ScopedTrainHooks(const TrainHooks* hooks) : previous_(current_train_hooks) {
  current_train_hooks = hooks;
}

ScopedTrainHooks::~ScopedTrainHooks() { current_train_hooks = previous_; }

void notify_train_progress(int64_t done, int64_t total) {
  if (current_train_hooks && current_train_hooks->progress)
    current_train_hooks->progress(done, total);
}

void notify_checkpoint_saved(const std::filesystem::path& run_dir) {
  if (current_train_hooks && current_train_hooks->checkpoint)
    current_train_hooks->checkpoint(run_dir);
}

}  // namespace gairl
