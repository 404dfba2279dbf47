#include "common/settings_table.hpp"

#include <charconv>

namespace tether {

std::string describeSetting(double value) {
  char text[32];
  const std::to_chars_result end = std::to_chars(text, text + sizeof(text), value);
  return std::string(text, end.ptr);
}

std::string describeSetting(int value) {
  return std::to_string(value);
}

std::string describeSetting(const Eigen::Vector3d& value) {
  std::string text = "[";  // appended (GCC 12 warns on operator+ chains of temporaries here)
  text += describeSetting(value.x());
  text += ", ";
  text += describeSetting(value.y());
  text += ", ";
  text += describeSetting(value.z());
  text += "]";
  return text;
}

}  // namespace tether
