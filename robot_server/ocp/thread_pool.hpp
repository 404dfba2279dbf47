#pragma once
// A small fixed pool of std::threads for the solver's parallel loops. The calling thread takes part
// as worker 0, and the workers take its nice value for its work (the MPC thread's, above
// background work). Work is split into one contiguous index range per worker, so which thread
// computes an index never changes the result.

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace tether {

class ThreadPool {
 public:
  /// num_threads >= 1 workers including the caller (num_threads - 1 threads are started).
  explicit ThreadPool(int num_threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int numThreads() const { return num_threads_; }

  /// Calls body(begin, end, worker) for worker w on [w count / W, (w + 1) count / W), and returns
  /// when all are done. body must not throw. Not reentrant.
  void parallelFor(int count, const std::function<void(int, int, int)>& body);

 private:
  void workerLoop(int worker);
  void runRange(int worker);

  int num_threads_;
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable start_;
  std::condition_variable done_;
  const std::function<void(int, int, int)>* body_ = nullptr;
  int count_ = 0;
  int caller_nice_ = 0;  // the caller's nice value at the newest parallelFor
  std::uint64_t generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
};

}  // namespace tether
