#include "headstart/io/option_json.hpp"

#include <fmt/format.h>

#include "headstart/core/error.hpp"

namespace headstart {

nlohmann::json optionValueJson(const OptionValue& v) {
  if (const bool* b = std::get_if<bool>(&v)) return *b;
  if (const long long* i = std::get_if<long long>(&v)) return *i;
  if (const double* d = std::get_if<double>(&v)) return *d;
  return std::get<std::string>(v);
}

OptionValue optionValueFromJson(const OptionSpec& spec, const nlohmann::json& j,
                                const std::string& label) {
  OptionValue v;
  switch (spec.type) {
    case OptionType::Flag:
      if (!j.is_boolean())
        throw InputError(fmt::format("{} must be true or false, not {}", label, j.dump()));
      v = j.get<bool>();
      break;
    case OptionType::Integer:
      if (j.is_number_integer())
        v = j.get<long long>();
      else if (j.is_number_float() &&
               j.get<double>() == static_cast<double>(static_cast<long long>(j.get<double>())))
        v = static_cast<long long>(j.get<double>());
      else
        throw InputError(fmt::format("{} must be an integer, not {}", label, j.dump()));
      break;
    case OptionType::Real:
      if (!j.is_number() || j.is_boolean())
        throw InputError(fmt::format("{} must be a number, not {}", label, j.dump()));
      v = j.get<double>();
      break;
    default:
      if (!j.is_string())
        throw InputError(fmt::format("{} must be a string, not {}", label, j.dump()));
      v = j.get<std::string>();
  }
  checkOptionValue(spec, v, label);
  return v;
}

}  // namespace headstart
