#pragma once
// What the daemon tests need of an operator: a target streamed over DDS from its own thread, at
// 500 Hz, until it is destroyed; and the text of a child process's log.

#include <atomic>
#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "common/clock.hpp"
#include "protocol/dds.hpp"

namespace tether::test {

inline std::string logText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class TargetStreamer {
 public:
  TargetStreamer(Writer<tether_TeleopTarget>& writer, const double (&x_d)[3])
      : thread_([this, &writer, x = std::array<double, 3>{x_d[0], x_d[1], x_d[2]}] {
          SteadyClock clock;
          tether_TeleopTarget t{};
          t.frame = tether_FRAME_WORLD;
          t.clutch_engaged = true;
          t.orientation_d[0] = 1.0;
          for (int i = 0; i < 3; ++i) t.x_d[i] = x[i];
          while (!stop_.load()) {
            t.seq += 1;
            t.stamp_ns = clock.now();
            writer.write(t);
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
          }
        }) {}
  ~TargetStreamer() {
    stop_.store(true);
    thread_.join();
  }
  TargetStreamer(const TargetStreamer&) = delete;
  TargetStreamer& operator=(const TargetStreamer&) = delete;

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace tether::test
