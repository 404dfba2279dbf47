#include "robot_server/daemon/tick_recorder.hpp"

#include <filesystem>
#include <vector>

namespace tether {

const std::array<TickRecorder::Column, 25>& TickRecorder::columns() {
  using R = const TickRecord&;
  // One column a line: its name and its value.
  // clang-format off
  static const std::array<Column, 25> kColumns = {{
      {"t_s",            [](R r) { return r.t; }},
      {"mode",           [](R r) { return static_cast<double>(r.mode); }},
      {"x_d_x",          [](R r) { return r.x_d.x(); }},
      {"x_d_y",          [](R r) { return r.x_d.y(); }},
      {"x_d_z",          [](R r) { return r.x_d.z(); }},
      {"v_d_x",          [](R r) { return r.v_d.x(); }},
      {"v_d_y",          [](R r) { return r.v_d.y(); }},
      {"v_d_z",          [](R r) { return r.v_d.z(); }},
      {"ee_x",           [](R r) { return r.ee_position.x(); }},
      {"ee_y",           [](R r) { return r.ee_position.y(); }},
      {"ee_z",           [](R r) { return r.ee_position.z(); }},
      {"ee_ref_x",       [](R r) { return r.ee_reference.x(); }},
      {"ee_ref_y",       [](R r) { return r.ee_reference.y(); }},
      {"ee_ref_z",       [](R r) { return r.ee_reference.z(); }},
      {"base_x",         [](R r) { return r.base_position.x(); }},
      {"base_y",         [](R r) { return r.base_position.y(); }},
      {"base_z",         [](R r) { return r.base_position.z(); }},
      {"force_x",        [](R r) { return r.contact_force.x(); }},
      {"force_y",        [](R r) { return r.contact_force.y(); }},
      {"force_z",        [](R r) { return r.contact_force.z(); }},
      {"policy_age_s",   [](R r) { return r.policy_age; }},
      {"tick_time_s",    [](R r) { return r.tick_time; }},
      {"policy_time_s",  [](R r) { return r.policy_time; }},
      {"qp_time_s",      [](R r) { return r.qp_time; }},
      {"applied_seq",    [](R r) { return static_cast<double>(r.applied_target_seq); }},
  }};
  // clang-format on
  return kColumns;
}

TickRecorder::TickRecorder(const std::string& path) {
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  std::vector<std::string> names;
  for (const Column& c : columns()) names.emplace_back(c.name);
  csv_ = std::make_unique<CsvRecorder>(path, std::move(names));
}

void TickRecorder::record(const TickRecord& tick) {
  std::array<double, 25> row;
  for (std::size_t i = 0; i < row.size(); ++i) row[i] = columns()[i].value(tick);
  csv_->record(row);
}

}  // namespace tether
