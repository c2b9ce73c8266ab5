// SPDX-License-Identifier: MIT
// A fixed set of threads that run one batch of indexed jobs at a time: the
// genetic search evaluates each loop's children, the validity checks each
// viewpoint, in parallel. Jobs write results by index, so the outcome does not
// depend on which thread ran what.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace fabmark::placement {

class WorkerPool {
 public:
  // `threads` counts the calling thread, which works too.
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  [[nodiscard]] int threads() const noexcept { return static_cast<int>(workers_.size()) + 1; }
  // Runs job(index, thread) for index in [0, count); returns when all are done.
  void run(std::size_t count, const std::function<void(std::size_t, int)>& job);

 private:
  void work(int thread);
  void drain(int thread);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const std::function<void(std::size_t, int)>* job_ = nullptr;
  std::size_t count_ = 0;
  std::atomic<std::size_t> next_{0};
  int busy_ = 0;
  std::uint64_t generation_ = 0;
  bool stop_ = false;
};

}  // namespace fabmark::placement
