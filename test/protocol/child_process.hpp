#pragma once
// A child process for the two-process tests and bench_link (posix_spawn, inherits the environment,
// so CYCLONEDDS_URI set by useTetherDdsConfig() reaches it). The destructor terminates and reaps
// it.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace tether::test {

class ChildProcess {
 public:
  /// argv[0] is a path, or with search_path a name looked up in PATH; with stdout_path, the child's
  /// standard output and its standard error (where Tether logs) go to that file.
  explicit ChildProcess(const std::vector<std::string>& argv, bool search_path = false,
                        const std::string& stdout_path = "") {
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    if (!stdout_path.empty()) {
      posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, stdout_path.c_str(),
                                       O_WRONLY | O_CREAT | O_TRUNC, 0644);
      posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
    }
    const int rc = search_path
                       ? posix_spawnp(&pid_, args[0], &actions, nullptr, args.data(), environ)
                       : posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) {
      throw std::runtime_error("posix_spawn " + argv[0] + " failed: " + std::to_string(rc));
    }
  }
  ~ChildProcess() {
    if (pid_ > 0 && !reaped_) {
      kill(pid_, SIGTERM);
      if (wait(5.0) < -1) {
        kill(pid_, SIGKILL);
        wait(5.0);
      }
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }

  /// True while the child has not exited.
  bool running() {
    if (reaped_) return false;
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      reaped_ = true;
      status_ = status;
    }
    return !reaped_;
  }

  /// Waits up to timeout_s; the exit code, -1 when killed by a signal, -2 on timeout.
  int wait(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (running() && std::chrono::steady_clock::now() < end) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (!reaped_) return -2;
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : -1;
  }

  void terminate() {
    if (!reaped_) kill(pid_, SIGTERM);
  }

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
};

}  // namespace tether::test
