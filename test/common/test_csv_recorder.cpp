#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/csv_recorder.hpp"

namespace tether {
namespace {

std::vector<std::vector<std::string>> readCsv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

TEST(CsvRecorder, WritesHeaderAndEveryRowExactly) {
  const std::string path = ::testing::TempDir() + "tether_recorder_test.csv";
  constexpr int kRows = 20000;
  {
    CsvRecorder recorder(path, {"t", "x", "y"}, {.flush_interval_s = 0.01, .queue_rows = kRows});
    for (int i = 0; i < kRows; ++i) {
      const double row[3] = {i * 1e-3, std::sin(i * 0.01), 1.0 / (i + 1)};
      ASSERT_TRUE(recorder.record(row));
    }
  }  // destructor drains and flushes
  const auto rows = readCsv(path);
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(kRows + 1));
  EXPECT_EQ(rows[0], (std::vector<std::string>{"t", "x", "y"}));
  for (int i = 0; i < kRows; ++i) {
    const auto& cells = rows[i + 1];
    ASSERT_EQ(cells.size(), 3u);
    // Shortest round-trip formatting: values come back bit-identical.
    ASSERT_EQ(std::stod(cells[0]), i * 1e-3);
    ASSERT_EQ(std::stod(cells[1]), std::sin(i * 0.01));
    ASSERT_EQ(std::stod(cells[2]), 1.0 / (i + 1));
  }
}

TEST(CsvRecorder, FullQueueDropsAndCountsInsteadOfBlocking) {
  const std::string path = ::testing::TempDir() + "tether_recorder_drop.csv";
  constexpr int kRows = 50000;
  std::uint64_t accepted = 0;
  std::uint64_t dropped = 0;
  std::uint64_t written = 0;
  {
    CsvRecorder recorder(path, {"k"}, {.flush_interval_s = 0.5, .queue_rows = 4});
    for (int i = 0; i < kRows; ++i) {
      const double row[1] = {static_cast<double>(i)};
      accepted += recorder.record(row);
    }
    recorder.close();
    dropped = recorder.rowsDropped();
    written = recorder.rowsWritten();
  }
  EXPECT_EQ(accepted + dropped, static_cast<std::uint64_t>(kRows));
  EXPECT_EQ(written, accepted);
  const auto rows = readCsv(path);
  ASSERT_EQ(rows.size(), written + 1);
  double previous = -1;
  for (std::size_t i = 1; i < rows.size(); ++i) {  // kept rows stay in order
    const double k = std::stod(rows[i][0]);
    ASSERT_GT(k, previous);
    previous = k;
  }
}

TEST(CsvRecorder, FlushesOnCadenceWhileOpen) {
  const std::string path = ::testing::TempDir() + "tether_recorder_flush.csv";
  CsvRecorder recorder(path, {"a", "b"}, {.flush_interval_s = 0.01, .queue_rows = 16});
  const double row[2] = {1.5, -2.0};
  ASSERT_TRUE(recorder.record(row));
  // Bounded wait (5 s) for the writer thread's periodic flush; no timing is asserted.
  std::vector<std::vector<std::string>> rows;
  for (int i = 0; i < 500 && rows.size() < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    rows = readCsv(path);
  }
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1], (std::vector<std::string>{"1.5", "-2"}));
}

TEST(CsvRecorder, Errors) {
  EXPECT_THROW(CsvRecorder("/nonexistent/dir/x.csv", {"a"}), std::runtime_error);
  EXPECT_THROW(CsvRecorder(::testing::TempDir() + "bad.csv", {"a,b"}), std::invalid_argument);
  CsvRecorder recorder(::testing::TempDir() + "width.csv", {"a", "b"});
  const double row[1] = {1.0};
  EXPECT_THROW(recorder.record(row), std::invalid_argument);
}

}  // namespace
}  // namespace tether
