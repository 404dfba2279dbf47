#pragma once
// Records named signals to a CSV file without ever blocking the caller's loop: record() copies a
// row into a preallocated SPSC queue; a writer thread of the recorder's own drains it to disk and
// flushes on a fixed cadence and when the recorder closes. A full queue drops the row and counts
// it.

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "common/spsc_queue.hpp"

namespace tether {

struct CsvRecorderOptions {
  double flush_interval_s = 0.5;
  std::size_t queue_rows = 8192;
  /// Real-time loops drop a row rather than wait (the default). A lockstep run, which has no
  /// deadline and must record every row, waits for the writer instead.
  bool wait_when_full = false;
};

class CsvRecorder {
 public:
  /// Opens (truncates) path and writes the header; throws std::runtime_error naming the file.
  CsvRecorder(const std::string& path, std::vector<std::string> columns,
              CsvRecorderOptions options = {});
  ~CsvRecorder();

  CsvRecorder(const CsvRecorder&) = delete;
  CsvRecorder& operator=(const CsvRecorder&) = delete;

  /// Queues one row (one value per column, in column order). Never allocates. When the queue is
  /// full it returns false and counts the row as dropped, or, with wait_when_full, waits for room.
  bool record(std::span<const double> values);

  /// Writes everything queued, flushes and closes the file. Idempotent; the destructor calls it.
  void close();

  const std::vector<std::string>& columns() const { return columns_; }
  std::uint64_t rowsDropped() const { return dropped_.load(std::memory_order_relaxed); }
  std::uint64_t rowsWritten() const { return written_.load(std::memory_order_relaxed); }
  const std::string& path() const { return path_; }

 private:
  void writerLoop();
  std::size_t drain();

  std::string path_;
  std::vector<std::string> columns_;
  CsvRecorderOptions options_;
  std::FILE* file_ = nullptr;
  SpscQueue<std::vector<double>> queue_;
  std::atomic<bool> closing_{false};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> written_{0};
  std::thread writer_;
};

}  // namespace tether
