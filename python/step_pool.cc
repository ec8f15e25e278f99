// StepPool: a generation counter under one mutex wakes the workers for each run().
#include "python/step_pool.h"

namespace gairl::py_bind {

StepPool::StepPool(int threads) {
  for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { work(t); });
}

StepPool::~StepPool() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    quit_ = true;
  }
  start_.notify_all();
  for (std::thread& w : workers_) w.join();
}

void StepPool::run_share(int t) {
  const auto T = static_cast<size_t>(threads());
  const auto i = static_cast<size_t>(t);
  try {
    for (size_t k = n_ * i / T; k < n_ * (i + 1) / T; ++k) (*fn_)(k);
  } catch (...) {
    std::lock_guard<std::mutex> lock(mu_);
    if (!error_) error_ = std::current_exception();
  }
}

void StepPool::work(int t) {
  uint64_t seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      start_.wait(lock, [&] { return quit_ || generation_ != seen; });
      if (quit_) return;
      seen = generation_;
    }
    run_share(t);
    std::lock_guard<std::mutex> lock(mu_);
    if (--pending_ == 0) done_.notify_one();
  }
}

void StepPool::run(size_t n, const std::function<void(size_t)>& fn) {
  fn_ = &fn;
  n_ = n;
  error_ = nullptr;
  if (!workers_.empty()) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      pending_ = static_cast<int>(workers_.size());
      ++generation_;
    }
    start_.notify_all();
  }
  run_share(0);
  if (!workers_.empty()) {
    std::unique_lock<std::mutex> lock(mu_);
    done_.wait(lock, [&] { return pending_ == 0; });
  }
  fn_ = nullptr;
  if (error_) std::rethrow_exception(error_);
}

}  // namespace gairl::py_bind
