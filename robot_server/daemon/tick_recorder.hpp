#pragma once
// The daemon's --record CSV: one row per WBC tick, its columns declared once.

#include <array>
#include <memory>
#include <string>

#include "common/csv_recorder.hpp"
#include "robot_server/server/server_status.hpp"

namespace tether {

class TickRecorder {
 public:
  /// Creates path's folder and the file (throws std::runtime_error naming it).
  explicit TickRecorder(const std::string& path);

  /// One row (WBC thread; never blocks: a full queue drops the row).
  void record(const TickRecord& tick);
  void close() { csv_->close(); }

  struct Column {
    const char* name;
    double (*value)(const TickRecord&);
  };
  static const std::array<Column, 25>& columns();

 private:
  std::unique_ptr<CsvRecorder> csv_;
};

}  // namespace tether
