// The threads gairl.vector steps its environments on (python/bindings.cc): threads - 1 workers
// kept for the vector environment's life, plus the calling thread. Environment i is always
// stepped by one thread, in one call, so the results do not depend on the number of threads.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace gairl::py_bind {

class StepPool {
 public:
  explicit StepPool(int threads);  // 1: no workers, everything on the calling thread
  ~StepPool();
  StepPool(const StepPool&) = delete;
  StepPool& operator=(const StepPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  // Calls fn(i) for every i in [0, n): thread t takes the contiguous share
  // [n t / threads, n (t + 1) / threads), the calling thread share 0. Returns when all are done;
  // rethrows the first exception thrown (the other shares still run to their end).
  void run(size_t n, const std::function<void(size_t)>& fn);

 private:
  void work(int t);
  void run_share(int t);

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable start_, done_;
  uint64_t generation_ = 0;
  int pending_ = 0;
  bool quit_ = false;
  const std::function<void(size_t)>* fn_ = nullptr;
  size_t n_ = 0;
  std::exception_ptr error_;
};

}  // namespace gairl::py_bind
