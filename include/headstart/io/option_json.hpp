// JSON records of bound options (headstart/core/option_set.hpp): each option under its JSON
// field, read back with the same checks as the command line's.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "headstart/core/option_set.hpp"

namespace headstart {

/// The value as JSON: a boolean, an integer, a number or a string.
nlohmann::json optionValueJson(const OptionValue& value);
/// A JSON value read as the option's (an integer for Integer, a number for Real, a string for
/// Choice and Text, a boolean for Flag), checked; InputError names `label`.
OptionValue optionValueFromJson(const OptionSpec& spec, const nlohmann::json& value,
                                const std::string& label);

/// Every option of the set, as {field: value}.
template <class T>
nlohmann::json optionsToJson(const OptionSet<T>& set, const T& value) {
  nlohmann::json out = nlohmann::json::object();
  for (const BoundOption<T>& o : set.options()) out[o.spec.field] = optionValueJson(o.get(value));
  return out;
}

/// Sets the fields named in a JSON object; an unknown field is an InputError naming `where`,
/// the field and the nearest known one.
template <class T>
void optionsFromJson(const OptionSet<T>& set, const nlohmann::json& object, T& target,
                     const std::string& where) {
  if (!object.is_object()) throw InputError(where + ": must be an object of options");
  for (const auto& [key, value] : object.items()) {
    const BoundOption<T>& o = set.require(key, where);
    o.set(target, optionValueFromJson(o.spec, value, where + ": " + key));
  }
}

}  // namespace headstart
