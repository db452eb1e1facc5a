// The option registry: each option that more than one place reads is defined once here, with
// its name (the command line's, without dashes), its JSON field (in records such as the
// generator's parameters and the bench settings), its type, its range or choices and its help
// text. The CLI builds its options from it, the library validates against it, and
// `headstart help options` prints it (docs/options.md is that output, checked by a test).
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace headstart {

/// Integer and Real: numbers in [min, max]; Choice: one of `choices`; Flag: a switch given
/// without a value; Text: any string.
enum class OptionType { Integer, Real, Choice, Flag, Text };

struct OptionSpec {
  std::string name;   ///< "time-limit": the command line's --time-limit
  std::string field;  ///< "time_limit": the key in JSON records
  OptionType type = OptionType::Real;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  std::vector<std::string> choices;  ///< OptionType::Choice
  std::string help;
  std::string group;  ///< what it belongs to: "solver", "generator", "training", ...
};

/// Every registered option, by group and then name.
const std::vector<OptionSpec>& optionRegistry();
/// The option of that name (or JSON field); std::out_of_range for one not registered (a
/// programming error, not bad input).
const OptionSpec& optionSpec(const std::string& nameOrField);

/// Throws InputError "WHERE: FIELD must be in [MIN, MAX], not VALUE" (also for NaN, and for a
/// fraction given to an integer option).
void requireInRange(const std::string& nameOrField, double value, const std::string& where = "");
/// Throws InputError "WHERE: FIELD must be one of A, B, not "VALUE"".
void requireChoice(const std::string& nameOrField, const std::string& value,
                   const std::string& where = "");

/// The registry as a Markdown table (docs/options.md).
std::string optionsMarkdown();
/// Options as a Markdown table, by group in the order given; `defaults` (when not empty) holds
/// each option's default as text, in the same order.
std::string optionsMarkdown(const std::vector<OptionSpec>& specs,
                            const std::vector<std::string>& defaults = {});

}  // namespace headstart
