#include "robot_server/ocp/thread_pool.hpp"

#include <stdexcept>
#include <string>

#include "common/rate_loop.hpp"

namespace tether {

ThreadPool::ThreadPool(int num_threads) : num_threads_(num_threads) {
  if (num_threads < 1) {
    throw std::invalid_argument("ocp: thread pool needs at least 1 thread (got " +
                                std::to_string(num_threads) + ")");
  }
  threads_.reserve(static_cast<std::size_t>(num_threads - 1));
  for (int w = 1; w < num_threads; ++w) threads_.emplace_back([this, w] { workerLoop(w); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_.notify_all();
  for (std::thread& thread : threads_) thread.join();
}

void ThreadPool::runRange(int worker) {
  const long long count = count_;
  const int begin = static_cast<int>(count * worker / num_threads_);
  const int end = static_cast<int>(count * (worker + 1) / num_threads_);
  if (begin < end) (*body_)(begin, end, worker);
}

void ThreadPool::parallelFor(int count, const std::function<void(int, int, int)>& body) {
  if (num_threads_ == 1) {
    if (count > 0) body(0, count, 0);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    body_ = &body;
    count_ = count;
    pending_ = num_threads_ - 1;
    ++generation_;
  }
  start_.notify_all();
  runRange(0);
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [this] { return pending_ == 0; });
  body_ = nullptr;
}

void ThreadPool::workerLoop(int worker) {
  // The MPC's workers stay below the real-time loops (the WBC, a simulator's physics).
  requestNormalScheduling(0);
  std::uint64_t seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    runRange(worker);
    bool last = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last = --pending_ == 0;
    }
    if (last) done_.notify_one();
  }
}

}  // namespace tether
