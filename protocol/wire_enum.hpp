#pragma once
// An enum field of a sample, read as the 32-bit integer it carries: loading a value outside the
// enum's as the enum is undefined behaviour in C++. Cyclone refuses such a value on writing and on
// reading, but a sample may come by another way (in process, from a test's hostile double), so a
// check judges the integer before the field is used as its type.
//
//   if (!wireEnumIn(m.mode, tether_ROBOT_MODE_RUNNING, tether_ROBOT_MODE_FAULT)) refuse("mode");

#include <cstdint>
#include <cstring>
#include <type_traits>

namespace tether {

/// The field's value as the integer on the wire, never loaded as the enum.
template <typename E>
std::int32_t wireEnum(const E& field) {
  static_assert(std::is_enum_v<E> && sizeof(E) == sizeof(std::int32_t));
  std::int32_t raw = 0;
  std::memcpy(&raw, &field, sizeof raw);
  return raw;
}

/// True when the field holds one of first..last (the enum's values, in order).
template <typename E>
bool wireEnumIn(const E& field, E first, E last) {
  const std::int32_t raw = wireEnum(field);
  return raw >= static_cast<std::int32_t>(first) && raw <= static_cast<std::int32_t>(last);
}

}  // namespace tether
