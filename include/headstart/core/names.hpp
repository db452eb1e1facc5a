// Names: one table per enum, written once beside the enum (EnumNames<E>), from which every
// enum's text form, parsing and list of choices follow; and the nearest known name to a
// misspelt one, for "did you mean" in every error that names an unknown word.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace headstart {

/// Specialise for an enum E with `static constexpr std::array<std::pair<E, const char*>, N>
/// table`: the names, in the order help texts and docs list them.
template <class E>
struct EnumNames;

template <class E>
concept NamedEnum = std::is_enum_v<E> && requires {
  EnumNames<E>::table;
};

/// The enum's name in its table ("?" for a value outside it).
template <NamedEnum E>
const char* enumName(E value) {
  for (const auto& [v, name] : EnumNames<E>::table)
    if (v == value) return name;
  return "?";
}

/// The value of that name, or nothing.
template <NamedEnum E>
std::optional<E> enumFromName(std::string_view name) {
  for (const auto& [v, n] : EnumNames<E>::table)
    if (std::string_view(n) == name) return v;
  return std::nullopt;
}

/// Every name, in the table's order.
template <NamedEnum E>
std::vector<std::string> enumChoices() {
  std::vector<std::string> out;
  for (const auto& entry : EnumNames<E>::table) out.emplace_back(entry.second);
  return out;
}

/// Levenshtein distance (insertions, deletions, substitutions).
std::size_t editDistance(std::string_view a, std::string_view b);
/// The known name nearest to `word` when near enough to be a misspelling of it (at most a
/// quarter of its length plus one edits, at least two), else "".
std::string nearestName(std::string_view word, const std::vector<std::string>& names);
/// " (did you mean NAME?)" for the nearest name, else "".
std::string didYouMean(std::string_view word, const std::vector<std::string>& names);

}  // namespace headstart
