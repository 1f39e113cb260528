// Enumerations that files and flags name: one table of (value, name) pairs per
// enumeration serves both directions and the list in a message, so that each
// name is written once.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

namespace pmlab {

template <class E>
struct EnumName {
  E value;
  const char* name;
};

// The name of `value`, "?" when the table lacks it.
template <class E, size_t N>
const char* enum_name(const EnumName<E> (&names)[N], E value) {
  for (const EnumName<E>& n : names)
    if (n.value == value) return n.name;
  return "?";
}

// The value named `text`, if any.
template <class E, size_t N>
std::optional<E> enum_value(const EnumName<E> (&names)[N], const std::string& text) {
  for (const EnumName<E>& n : names)
    if (text == n.name) return n.value;
  return std::nullopt;
}

// The names in table order, "a, b, c", or with `last` before the last one
// ("a, b or c").
template <class E, size_t N>
std::string enum_list(const EnumName<E> (&names)[N], const char* last = ", ") {
  std::string s;
  for (size_t i = 0; i < N; ++i)
    s += (i == 0 ? "" : i + 1 == N ? last : ", ") + std::string(names[i].name);
  return s;
}

}  // namespace pmlab
