#include "robot_server/ocp/thread_pool.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <stdexcept>
#include <string>

#include "common/rate_loop.hpp"

namespace tether {
namespace {

id_t threadId() {
  return static_cast<id_t>(::syscall(SYS_gettid));
}

/// The calling thread's nice value (0 when it cannot be read).
int threadNice() {
  errno = 0;
  const int nice = ::getpriority(PRIO_PROCESS, threadId());
  return errno == 0 ? nice : 0;
}

}  // namespace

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
    caller_nice_ = threadNice();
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
  int nice = threadNice();
  bool nice_refused = false;  // not permitted: the worker keeps its own
  for (;;) {
    int wanted = 0;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      wanted = caller_nice_;
    }
    // The caller's work at the caller's priority (scheduling only: the result is the same).
    if (wanted != nice && !nice_refused) {
      if (::setpriority(PRIO_PROCESS, threadId(), wanted) == 0) {
        nice = wanted;
      } else {
        nice_refused = true;
      }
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
