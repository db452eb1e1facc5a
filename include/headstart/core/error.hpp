// Error types shared by every module: bad input versus misuse.
#pragma once

#include <stdexcept>
#include <string>

namespace headstart {

/// A message cut to at most about kMaxMessageChars: its beginning and its end, and how much
/// was left out between them (a 50 MB cell is not echoed whole).
inline constexpr std::size_t kMaxMessageChars = 2000;
std::string cutMessage(const std::string& message);

/// Bad input: a file, a field or a value that headstart cannot accept.
/// The message names the field and the value (cut where it is huge: cutMessage); the CLI
/// maps it to exit status 2.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(cutMessage(message)) {}
};

/// Throws an InputError of the form "<field>: <message>".
[[noreturn]] void failField(const std::string& field, const std::string& message);

/// Formats a number for messages and reports: shortest form that reads back exactly.
std::string formatNumber(double value);

}  // namespace headstart
