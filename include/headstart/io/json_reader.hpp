// Typed access to JSON documents with error messages that name the file, the field path and
// the offending value. Every reader of headstart's formats goes through it.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace headstart {

/// headstart's formats nest a few levels; a document deeper than this is refused.
inline constexpr int kMaxJsonDepth = 64;

/// Parses text; a syntax error becomes an InputError "<source>:<line>:<column>: ...", and so
/// does nesting deeper than kMaxJsonDepth.
nlohmann::json parseJson(const std::string& text, const std::string& source);

/// A position in a JSON document: the value and its path, e.g. tasks[3].deadline.
class JsonNode {
 public:
  JsonNode(const nlohmann::json& value, std::string path)
      : value_(&value), path_(std::move(path)) {}

  const nlohmann::json& value() const { return *value_; }
  const std::string& path() const { return path_; }

  bool has(const std::string& key) const;
  /// The member `key` (must exist); object required.
  JsonNode at(const std::string& key) const;
  std::optional<JsonNode> find(const std::string& key) const;
  JsonNode at(std::size_t index) const;

  std::size_t arraySize() const;  ///< requires an array
  double number() const;          ///< requires a finite number
  /// A number, or infinity for JSON null (how "cannot" and "unreachable" are written).
  double numberOrNullAsInfinity() const;
  long long integer() const;  ///< requires an integer that fits a long long
  long long integer(long long lo, long long hi) const;  ///< ... within [lo, hi]
  std::uint64_t unsignedInteger() const;                ///< requires an integer >= 0
  std::string string() const;
  bool boolean() const;
  void requireObject() const;

  [[noreturn]] void fail(const std::string& message) const;

 private:
  const nlohmann::json* value_;
  std::string path_;
};

/// Indented JSON in which arrays of numbers (points, matrix rows) stay on one line, so that
/// files stay small and readable. Ends with a newline.
std::string prettyJson(const nlohmann::json& value);

/// A short rendering of a JSON value for messages (strings quoted, long values cut).
std::string describeJson(const nlohmann::json& value);

}  // namespace headstart
