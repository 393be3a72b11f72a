// The names of an enum's values, written once as a table that serves both directions: a value's name for
// output, a name's value for input, and the list of names for the error that refuses an unknown one.
//
//   enum class Split { Train, Validation, Test };
//   inline constexpr EnumName<Split> kSplitNames[] = {
//       {Split::Train, "Train"}, {Split::Validation, "Validation"}, {Split::Test, "Test"}};
//   name_of(kSplitNames, Split::Test)        → "Test"
//   value_of(kSplitNames, "Validation")      → Split::Validation (std::nullopt for an unknown name)
//   names_joined(kSplitNames)                → "Train, Validation, Test"
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace snnpilot {

template <class E>
struct EnumName {
  E value;
  const char* name;
};

/// `value`'s name; `otherwise` for a value the table does not hold (a cast from a bad integer).
template <class E, std::size_t N>
constexpr const char* name_of(const EnumName<E> (&names)[N], E value, const char* otherwise = "?") {
  for (const auto& n : names)
    if (n.value == value) return n.name;
  return otherwise;
}

/// The value called `name`, matched exactly.
template <class E, std::size_t N>
constexpr std::optional<E> value_of(const EnumName<E> (&names)[N], std::string_view name) {
  for (const auto& n : names)
    if (name == n.name) return n.value;
  return std::nullopt;
}

/// Every name, in table order.
template <class E, std::size_t N>
std::vector<std::string> names_list(const EnumName<E> (&names)[N]) {
  std::vector<std::string> out;
  for (const auto& n : names) out.emplace_back(n.name);
  return out;
}

/// Every name, in table order, joined by `separator` (for "known: a, b, c").
template <class E, std::size_t N>
std::string names_joined(const EnumName<E> (&names)[N], std::string_view separator = ", ") {
  std::string out;
  for (const auto& n : names) {
    if (!out.empty()) out += separator;
    out += n.name;
  }
  return out;
}

}  // namespace snnpilot
