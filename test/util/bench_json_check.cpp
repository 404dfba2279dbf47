// tether_bench_json_check <bench> [args...]: runs a bench and fails unless it exits with status 0
// and its standard output is exactly one JSON object (whitespace around it aside), the contract of
// every bench_* with --json. Its standard error passes through. The test suite runs each bench this
// way with --quick --json, so a bench that breaks fails the suite.

#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include <nlohmann/json.hpp>

namespace {

/// Runs argv with its stdout into `out`; the wait status, or -1 when it could not be started.
int runCapturing(char** argv, std::string& out) {
  int fds[2];
  if (pipe(fds) != 0) return -1;
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    close(fds[0]);
    close(fds[1]);
    execv(argv[0], argv);
    std::fprintf(stderr, "bench_json_check: cannot run %s: %s\n", argv[0], std::strerror(errno));
    _exit(127);
  }
  close(fds[1]);
  char buffer[4096];
  for (;;) {
    const ssize_t n = read(fds[0], buffer, sizeof(buffer));
    if (n > 0) {
      out.append(buffer, static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: tether_bench_json_check <bench> [args...]\n");
    return 2;
  }
  std::string out;
  const int status = runCapturing(argv + 1, out);
  if (status < 0) {
    std::fprintf(stderr, "bench_json_check: could not run %s\n", argv[1]);
    return 1;
  }
  if (WIFSIGNALED(status)) {
    std::fprintf(stderr, "bench_json_check: %s died of signal %d; its stdout:\n%s\n", argv[1],
                 WTERMSIG(status), out.c_str());
    return 1;
  }
  if (WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "bench_json_check: %s exited with status %d; its stdout:\n%s\n", argv[1],
                 WEXITSTATUS(status), out.c_str());
    return 1;
  }
  // parse() takes one value and rejects anything after it but whitespace; NaN is no JSON number.
  const nlohmann::json value = nlohmann::json::parse(out, nullptr, false);
  if (value.is_discarded() || !value.is_object() || value.empty()) {
    std::fprintf(stderr,
                 "bench_json_check: the stdout of %s is not exactly one non-empty JSON object:\n"
                 "%s\n",
                 argv[1], out.c_str());
    return 1;
  }
  std::printf("%s: one JSON object, %zu key(s): %s\n", argv[1], value.size(), value.dump().c_str());
  return 0;
}
