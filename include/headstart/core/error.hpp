// Error types shared by every module: bad input versus misuse.
#pragma once

#include <stdexcept>
#include <string>

namespace headstart {

/// Bad input: a file, a field or a value that headstart cannot accept.
/// The message names the field and the value; the CLI maps it to exit status 2.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

/// Throws an InputError of the form "<field>: <message>".
[[noreturn]] void failField(const std::string& field, const std::string& message);

/// Formats a number for messages and reports: shortest form that reads back exactly.
std::string formatNumber(double value);

}  // namespace headstart
