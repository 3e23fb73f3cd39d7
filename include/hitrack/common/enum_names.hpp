#pragma once
// One table per enumeration for both directions, value → name (for logs,
// summaries and messages) and name → value (for scenario files and the CLI),
// so that the two can never disagree:
//
//   constexpr EnumName<GateSource> kGateSourceNames[] = {
//       {GateSource::current, "current"}, {GateSource::desired, "desired"}};
//   enum_name(GateSource::current, kGateSourceNames)        // "current"
//   enum_from_name("desired", kGateSourceNames)             // GateSource::desired
//   enum_name_list(kGateSourceNames)                        // "'current' or 'desired'"

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace hitrack {

template <class E>
struct EnumName {
  E value;
  const char* name;
};

/// The name of `value` in `names`, or `unknown` if the table has none.
/// @realtime (a linear search of a static table; returns a static string)
template <class E, std::size_t N>
constexpr const char* enum_name(E value, const EnumName<E> (&names)[N],
                                const char* unknown = "unknown") noexcept {
  for (const EnumName<E>& entry : names)
    if (entry.value == value) return entry.name;
  return unknown;
}

/// The value named `name` in `names`; nullopt if none is.
template <class E, std::size_t N>
constexpr std::optional<E> enum_from_name(std::string_view name,
                                          const EnumName<E> (&names)[N]) noexcept {
  for (const EnumName<E>& entry : names)
    if (name == entry.name) return entry.value;
  return std::nullopt;
}

/// The names quoted, for messages: "'a', 'b' or 'c'".
/// @setup
template <class E, std::size_t N>
std::string enum_name_list(const EnumName<E> (&names)[N], const char* conjunction = "or") {
  std::string list;
  for (std::size_t i = 0; i < N; ++i) {
    if (i > 0) list += i + 1 == N ? std::string(" ") + conjunction + " " : ", ";
    list += std::string("'") + names[i].name + "'";
  }
  return list;
}

}  // namespace hitrack
