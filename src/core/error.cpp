#include "headstart/core/error.hpp"

#include <fmt/format.h>
#include <cmath>

namespace headstart {

void failField(const std::string& field, const std::string& message) {
  throw InputError(field + ": " + message);
}

std::string formatNumber(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "infinity" : "-infinity";
  return fmt::format("{}", value);
}

std::string cutMessage(const std::string& message) {
  if (message.size() <= kMaxMessageChars) return message;
  // Cut between UTF-8 characters (Python turns the message into a str).
  const auto continuation = [&](std::size_t i) {
    return (static_cast<unsigned char>(message[i]) & 0xC0) == 0x80;
  };
  std::size_t head = kMaxMessageChars * 3 / 4, from = message.size() - kMaxMessageChars / 4;
  while (head > 0 && continuation(head)) --head;
  while (from < message.size() && continuation(from)) ++from;
  return message.substr(0, head) + fmt::format(" [... {} bytes left out ...] ", from - head) +
         message.substr(from);
}

}  // namespace headstart
