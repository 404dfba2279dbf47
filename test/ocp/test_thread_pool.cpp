#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "robot_server/ocp/thread_pool.hpp"

namespace tether {
namespace {

int ownNice() {
  return ::getpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)));
}

TEST(ThreadPool, EachWorkerCoversItsRangeAtTheCallersNiceValue) {
  // In a thread of its own, so that only this caller's nice value changes (raising it is always
  // permitted).
  std::vector<int> covered(10, 0);
  std::vector<int> seen;
  // Above whatever the suite runs at (under `nice` too), up to the highest value, 19.
  const int base = std::min(ownNice(), 17);
  const std::vector<int> values = {base + 1, base + 2};
  std::thread caller([&] {
    ThreadPool pool(2);
    for (const int nice : values) {
      ASSERT_EQ(::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), nice), 0);
      std::atomic<int> worker_nice{-100};
      pool.parallelFor(10, [&](int begin, int end, int worker) {
        for (int i = begin; i < end; ++i) ++covered[static_cast<std::size_t>(i)];
        if (worker == 1) worker_nice = ownNice();
      });
      seen.push_back(worker_nice.load());
    }
  });
  caller.join();
  EXPECT_EQ(seen, values);
  EXPECT_EQ(covered, std::vector<int>(10, 2));
}

}  // namespace
}  // namespace tether
