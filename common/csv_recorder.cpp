#include "common/csv_recorder.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

namespace tether {

CsvRecorder::CsvRecorder(const std::string& path, std::vector<std::string> columns,
                         CsvRecorderOptions options)
    : path_(path),
      columns_(std::move(columns)),
      options_(options),
      queue_(options.queue_rows, std::vector<double>(columns_.size(), 0.0)) {
  if (columns_.empty()) throw std::invalid_argument("csv recorder " + path + ": no columns");
  for (const std::string& column : columns_) {
    if (column.empty() || column.find_first_of(",\"\n\r") != std::string::npos) {
      throw std::invalid_argument("csv recorder " + path + ": bad column name '" + column + "'");
    }
  }
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) {
    throw std::runtime_error("csv recorder: cannot open " + path +
                             " for writing: " + std::strerror(errno));
  }
  std::string header;
  for (std::size_t i = 0; i < columns_.size(); ++i) header += (i ? "," : "") + columns_[i];
  header += '\n';
  std::fputs(header.c_str(), file_);
  writer_ = std::thread([this] { writerLoop(); });
}

CsvRecorder::~CsvRecorder() {
  close();
}

bool CsvRecorder::record(std::span<const double> values) {
  if (values.size() != columns_.size()) {
    throw std::invalid_argument("csv recorder " + path_ + ": row has " +
                                std::to_string(values.size()) + " values for " +
                                std::to_string(columns_.size()) + " columns");
  }
  std::vector<double>* slot = queue_.beginPush();
  while (slot == nullptr && options_.wait_when_full) {
    std::this_thread::yield();
    slot = queue_.beginPush();
  }
  if (slot == nullptr) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  std::copy(values.begin(), values.end(), slot->begin());
  queue_.commitPush();
  return true;
}

std::size_t CsvRecorder::drain() {
  std::size_t rows = 0;
  fmt::memory_buffer line;
  while (const std::vector<double>* row = queue_.front()) {
    line.clear();
    for (std::size_t i = 0; i < row->size(); ++i) {
      if (i) line.push_back(',');
      fmt::format_to(std::back_inserter(line), "{}", (*row)[i]);
    }
    line.push_back('\n');
    queue_.pop();
    std::fwrite(line.data(), 1, line.size(), file_);
    ++rows;
  }
  written_.fetch_add(rows, std::memory_order_relaxed);
  return rows;
}

void CsvRecorder::writerLoop() {
  using namespace std::chrono;
  const auto flush_interval =
      duration_cast<steady_clock::duration>(duration<double>(options_.flush_interval_s));
  auto next_flush = steady_clock::now() + flush_interval;
  while (!closing_.load(std::memory_order_acquire)) {
    if (drain() == 0) std::this_thread::sleep_for(milliseconds(2));
    if (steady_clock::now() >= next_flush) {
      std::fflush(file_);
      next_flush += flush_interval;
    }
  }
  drain();
}

void CsvRecorder::close() {
  if (file_ == nullptr) return;
  closing_.store(true, std::memory_order_release);
  if (writer_.joinable()) writer_.join();
  std::fclose(file_);
  file_ = nullptr;
}

}  // namespace tether
