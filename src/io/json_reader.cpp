#include "headstart/io/json_reader.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <vector>

#include "headstart/core/error.hpp"

namespace headstart {

namespace {
struct TooDeep {
  std::size_t offset;
};
}  // namespace

nlohmann::json parseJson(const std::string& text, const std::string& source) {
  try {
    // The depth is bounded while parsing: the library itself accepts any depth, and a deeply
    // nested document overflows the stack later, in dump() or the destructor.
    const nlohmann::json::parser_callback_t bound = [](int depth, nlohmann::json::parse_event_t,
                                                       nlohmann::json&) {
      if (depth > kMaxJsonDepth) throw TooDeep{0};
      return true;
    };
    return nlohmann::json::parse(text, bound);
  } catch (const TooDeep&) {
    throw InputError(
        fmt::format("{}: invalid JSON: nested deeper than {} levels", source, kMaxJsonDepth));
  } catch (const nlohmann::json::parse_error& e) {
    // Turn the byte offset into a line and column.
    std::size_t line = 1, column = 1;
    const std::size_t end = std::min<std::size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
    for (std::size_t i = 0; i < end; ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string what = e.what();
    if (auto pos = what.find("syntax error"); pos != std::string::npos) what = what.substr(pos);
    throw InputError(fmt::format("{}:{}:{}: invalid JSON: {}", source, line, column, what));
  } catch (const nlohmann::json::exception& e) {
    // Out-of-range numbers such as 1e999.
    std::string what = e.what();
    if (auto pos = what.find("] "); pos != std::string::npos) what = what.substr(pos + 2);
    throw InputError(fmt::format("{}: invalid JSON: {}", source, what));
  }
}

namespace {
bool isPrimitive(const nlohmann::json& v) {
  return !v.is_object() && !v.is_array();
}

// A point or a short tuple: an array of at most three primitives.
bool isTuple(const nlohmann::json& v) {
  if (!v.is_array() || v.size() > 3) return false;
  for (const auto& e : v)
    if (!isPrimitive(e)) return false;
  return true;
}

// Arrays printed on one line: of primitives (a matrix row), or of tuples (a polygon).
bool isFlat(const nlohmann::json& v) {
  if (!v.is_array()) return false;
  for (const auto& e : v)
    if (!isPrimitive(e) && !isTuple(e)) return false;
  return true;
}

void pretty(const nlohmann::json& v, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  if (v.is_object() && !v.empty()) {
    out += "{\n";
    // Identification first (format, version, name, ...), then the rest alphabetically.
    static const std::vector<std::string> first = {"format", "version", "name", "instance",
                                                   "method"};
    std::vector<std::string> keys;
    for (const auto& k : first)
      if (v.contains(k)) keys.push_back(k);
    for (auto it = v.begin(); it != v.end(); ++it)
      if (std::find(first.begin(), first.end(), it.key()) == first.end()) keys.push_back(it.key());
    for (std::size_t n = 0; n < keys.size(); ++n) {
      out += pad + "  " + nlohmann::json(keys[n]).dump() + ": ";
      pretty(v.at(keys[n]), indent + 2, out);
      out += n + 1 < keys.size() ? ",\n" : "\n";
    }
    out += pad + "}";
  } else if (v.is_array() && !v.empty() && !isFlat(v)) {
    out += "[\n";
    for (std::size_t i = 0; i < v.size(); ++i) {
      out += pad + "  ";
      pretty(v[i], indent + 2, out);
      out += i + 1 < v.size() ? ",\n" : "\n";
    }
    out += pad + "]";
  } else {
    out += v.dump();
  }
}
}  // namespace

std::string prettyJson(const nlohmann::json& value) {
  std::string out;
  pretty(value, 0, out);
  out += "\n";
  return out;
}

std::string describeJson(const nlohmann::json& value) {
  // Containers are described, not dumped: a message must stay short whatever the input.
  if (value.is_array()) return fmt::format("array of {} elements", value.size());
  if (value.is_object()) return fmt::format("object of {} members", value.size());
  std::string s = value.is_string() ? value.get<std::string>() : value.dump();
  if (s.size() > 40) {
    // Cut before a UTF-8 sequence, never inside one (a cut one is not UTF-8, and the dump
    // below would throw; found by fuzz_instance).
    std::size_t n = 37;
    while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
    s = s.substr(0, n) + "...";
  }
  if (value.is_string())
    s = nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  return fmt::format("{} {}", value.type_name(), s);
}

void JsonNode::fail(const std::string& message) const {
  throw InputError((path_.empty() ? std::string("document") : path_) + ": " + message);
}

void JsonNode::requireObject() const {
  if (!value_->is_object()) fail("expected an object, got " + describeJson(*value_));
}

bool JsonNode::has(const std::string& key) const {
  return value_->is_object() && value_->contains(key);
}

JsonNode JsonNode::at(const std::string& key) const {
  requireObject();
  auto it = value_->find(key);
  if (it == value_->end()) fail("missing required field \"" + key + "\"");
  return JsonNode(*it, path_.empty() ? key : path_ + "." + key);
}

std::optional<JsonNode> JsonNode::find(const std::string& key) const {
  requireObject();
  auto it = value_->find(key);
  if (it == value_->end()) return std::nullopt;
  return JsonNode(*it, path_.empty() ? key : path_ + "." + key);
}

JsonNode JsonNode::at(std::size_t index) const {
  return JsonNode((*value_)[index], fmt::format("{}[{}]", path_, index));
}

std::size_t JsonNode::arraySize() const {
  if (!value_->is_array()) fail("expected an array, got " + describeJson(*value_));
  return value_->size();
}

double JsonNode::number() const {
  if (!value_->is_number()) fail("expected a number, got " + describeJson(*value_));
  const double v = value_->get<double>();
  if (!std::isfinite(v)) fail(fmt::format("{} is not a finite number", value_->dump()));
  return v;
}

double JsonNode::numberOrNullAsInfinity() const {
  if (value_->is_null()) return INFINITY;
  return number();
}

long long JsonNode::integer() const {
  if (!value_->is_number_integer()) fail("expected an integer, got " + describeJson(*value_));
  if (value_->is_number_unsigned() &&
      value_->get<std::uint64_t>() > static_cast<std::uint64_t>(LLONG_MAX))
    fail(value_->dump() + " is out of range");
  return value_->get<long long>();
}

long long JsonNode::integer(long long lo, long long hi) const {
  const long long v = integer();
  if (v < lo || v > hi) fail(fmt::format("{} is outside [{}, {}]", v, lo, hi));
  return v;
}

std::uint64_t JsonNode::unsignedInteger() const {
  if (!value_->is_number_integer()) fail("expected an integer, got " + describeJson(*value_));
  if (!value_->is_number_unsigned()) fail(value_->dump() + " must not be negative");
  return value_->get<std::uint64_t>();
}

std::string JsonNode::string() const {
  if (!value_->is_string()) fail("expected a string, got " + describeJson(*value_));
  return value_->get<std::string>();
}

bool JsonNode::boolean() const {
  if (!value_->is_boolean()) fail("expected true or false, got " + describeJson(*value_));
  return value_->get<bool>();
}

}  // namespace headstart
