// Observers of the training that runs on this thread, for a program that embeds gairl (the Python
// module: its progress callback and Ctrl-C). The trainers report through them without knowing
// who listens; with none set (the command line) nothing is called and nothing changes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>

namespace gairl {

struct TrainHooks {
  // Every progress update of a trainer (each ProgressLine::update: every 64 steps of dqn/td3,
  // every batch of trpo/gail, every epoch of bc): `done` of `total` steps (bc: epochs).
  std::function<void(int64_t done, int64_t total)> progress;
  // After each checkpoint of `run_dir` is saved, when the run can be resumed from it (--resume);
  // may throw to end the training there.
  std::function<void(const std::filesystem::path& run_dir)> checkpoint;
};

// Sets this thread's hooks for the scope's life (the previous ones back after it).
class ScopedTrainHooks {
 public:
  explicit ScopedTrainHooks(const TrainHooks* hooks);
  ~ScopedTrainHooks();
  ScopedTrainHooks(const ScopedTrainHooks&) = delete;
  ScopedTrainHooks& operator=(const ScopedTrainHooks&) = delete;

 private:
  const TrainHooks* previous_;
};

// Called by the trainers: the current thread's hook, if any.
void notify_train_progress(int64_t done, int64_t total);
void notify_checkpoint_saved(const std::filesystem::path& run_dir);

}  // namespace gairl
