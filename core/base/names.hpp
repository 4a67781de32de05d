#pragma once
// Closed sets are enums, and each has one table of its names: the names the command line, the JSON
// reports and the scenario files use. The table is a constexpr function nameTable(E) beside the enum,
// found by argument-dependent lookup; toString, parseName, namesOf and nameList work on every such enum,
// so the command line's checks and the Python module's messages come from the same table.
//
//   enum class Verdict { kInside, kOutside, kUndecided };
//   constexpr auto nameTable(Verdict) {
//     return std::to_array<Named<Verdict>>({{Verdict::kInside, "inside"}, ...});
//   }
#include <array>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace mmrel {

/// One value of an enum and its name.
template <class E>
struct Named {
  E value;
  const char* name;
};

/// An enum with a name table.
template <class E>
concept NamedEnum = std::is_enum_v<E> && requires(E e) {
  nameTable(e);
};

/// The value's name ("?" for a value outside the table, which the tests rule out for every enum).
template <NamedEnum E>
constexpr const char* toString(E value) {
  for (const Named<E>& n : nameTable(E{}))
    if (n.value == value) return n.name;
  return "?";
}

/// The value of that name, or nothing.
template <NamedEnum E>
constexpr std::optional<E> parseName(std::string_view name) {
  for (const Named<E>& n : nameTable(E{}))
    if (name == n.name) return n.value;
  return std::nullopt;
}

/// Every name in the table's order, without the values in `except` (a choice that refuses some).
template <NamedEnum E>
std::vector<std::string> namesOf(std::initializer_list<E> except = {}) {
  std::vector<std::string> names;
  for (const Named<E>& n : nameTable(E{})) {
    bool excluded = false;
    for (E e : except) excluded = excluded || e == n.value;
    if (!excluded) names.emplace_back(n.name);
  }
  return names;
}

/// "crude, is or auto": the names for a message.
template <NamedEnum E>
std::string nameList(std::initializer_list<E> except = {}) {
  const std::vector<std::string> names = namesOf<E>(except);
  std::string list;
  for (std::size_t i = 0; i < names.size(); ++i)
    list += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  return list;
}

/// "\"fixed\", \"independent\" or \"correlated\"": the names quoted, for a scenario file's message.
template <NamedEnum E>
std::string quotedNameList(std::initializer_list<E> except = {}) {
  const std::vector<std::string> names = namesOf<E>(except);
  std::string list;
  for (std::size_t i = 0; i < names.size(); ++i)
    list += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + ("\"" + names[i] + "\"");
  return list;
}

namespace mc {
using mmrel::nameList;
using mmrel::namesOf;
using mmrel::parseName;
using mmrel::toString;
}  // namespace mc

}  // namespace mmrel
