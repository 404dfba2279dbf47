#pragma once
// The lines the default spdlog logger writes while a LogCapture lives, for tests that assert what
// a user is told. Install it before the threads that log start, remove it (destroy it) after.

#include <algorithm>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>

namespace tether::test {

class LogCapture {
 public:
  LogCapture() : sink_(std::make_shared<Sink>()) {
    spdlog::default_logger()->sinks().push_back(sink_);
  }
  ~LogCapture() {
    auto& sinks = spdlog::default_logger()->sinks();
    sinks.erase(std::remove(sinks.begin(), sinks.end(), sink_), sinks.end());
  }
  LogCapture(const LogCapture&) = delete;
  LogCapture& operator=(const LogCapture&) = delete;

  /// The captured lines holding `text`, at `level`.
  std::vector<std::string> linesWith(const std::string& text,
                                     spdlog::level::level_enum level) const {
    return sink_->linesWith(text, level);
  }

 private:
  class Sink : public spdlog::sinks::base_sink<std::mutex> {
   public:
    std::vector<std::string> linesWith(const std::string& text, spdlog::level::level_enum level) {
      std::lock_guard<std::mutex> lock(mutex_);
      std::vector<std::string> out;
      for (const auto& [l, line] : lines_) {
        if (l == level && line.find(text) != std::string::npos) out.push_back(line);
      }
      return out;
    }

   protected:
    void sink_it_(const spdlog::details::log_msg& msg) override {
      lines_.emplace_back(msg.level, std::string(msg.payload.data(), msg.payload.size()));
    }
    void flush_() override {}

   private:
    std::vector<std::pair<spdlog::level::level_enum, std::string>> lines_;
  };
  std::shared_ptr<Sink> sink_;
};

}  // namespace tether::test
