// Options bound to the fields they set, in the manner of HiGHS's option records: a struct's
// options are described once (name, help, range or choices, and the field itself), the
// default is the field's own initialiser, and visitors build the rest from that one
// description: the command line's flags (cli/options.hpp), JSON records (io/option_json.hpp),
// Python's keyword arguments (the bindings), validation and docs/options.md. A stage's
// options are an OptionSet of its options struct; a context that holds several of them
// nests their sets (OptionSet::nest), so that an option added to a stage reaches every
// surface without another line.
#pragma once

#include <fmt/format.h>

#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "headstart/core/error.hpp"
#include "headstart/core/names.hpp"
#include "headstart/core/option_registry.hpp"

namespace headstart {

/// A value of an option: Flag (bool), Integer (long long), Real (double), Choice and Text
/// (string).
using OptionValue = std::variant<bool, long long, double, std::string>;

/// The value as a person writes it: 1, 0.5, start, true.
std::string optionValueText(const OptionValue& value);
/// Throws InputError "LABEL must be ..." when the value does not fit the option (its type,
/// range or choices; NaN and infinities are refused). `label` names it ("--gap", "solve:
/// gap"); empty: the option's JSON field.
void checkOptionValue(const OptionSpec& spec, const OptionValue& value, const std::string& label);
/// Reads a value of the option from text (a command-line argument), checked.
OptionValue parseOptionText(const OptionSpec& spec, const std::string& text,
                            const std::string& label);

/// One option bound to a field of T.
template <class T>
struct BoundOption {
  OptionSpec spec;
  OptionValue defaultValue;  ///< the field's value in a default-made T
  std::function<OptionValue(const T&)> get;
  std::function<void(T&, const OptionValue&)> set;  ///< a value checkOptionValue accepted
};

template <class T>
class OptionSet {
 public:
  /// `group`: the group of the options added next (docs list options by group).
  explicit OptionSet(std::string group = "") : group_(std::move(group)) {}

  OptionSet& group(std::string g) {
    group_ = std::move(g);
    return *this;
  }

  /// A number (an integer type: Integer, a floating type: Real) in [lo, hi].
  template <class V, class Access>
  requires std::is_arithmetic_v<V> &&
      (!std::is_same_v<V, bool>)OptionSet& number(std::string name, Access access, double lo,
                                                  double hi, std::string help) {
    OptionSpec s = spec(std::move(name), std::move(help));
    s.type = std::is_integral_v<V> ? OptionType::Integer : OptionType::Real;
    s.min = lo;
    s.max = hi;
    return bind<V>(
        std::move(s), access,
        [](V v) -> OptionValue {
          if constexpr (std::is_integral_v<V>)
            return static_cast<long long>(v);
          else
            return static_cast<double>(v);
        },
        [](const OptionValue& v) {
          if constexpr (std::is_integral_v<V>)
            return static_cast<V>(std::get<long long>(v));
          else
            return static_cast<V>(std::holds_alternative<long long>(v)
                                      ? static_cast<double>(std::get<long long>(v))
                                      : std::get<double>(v));
        });
  }
  template <class V>
  requires std::is_arithmetic_v<V> &&
      (!std::is_same_v<V, bool>)OptionSet& number(std::string name, V T::*member, double lo,
                                                  double hi, std::string help) {
    return number<V>(std::move(name), memberAccess(member), lo, hi, std::move(help));
  }

  /// A switch given without a value on the command line (--first-feasible).
  OptionSet& flag(std::string name, bool T::*member, std::string help) {
    OptionSpec s = spec(std::move(name), std::move(help));
    s.type = OptionType::Flag;
    return bind<bool>(
        std::move(s), memberAccess(member), [](bool v) -> OptionValue { return v; },
        [](const OptionValue& v) { return std::get<bool>(v); });
  }
  /// A switch written "on" or "off".
  OptionSet& onOff(std::string name, bool T::*member, std::string help) {
    OptionSpec s = spec(std::move(name), std::move(help));
    s.type = OptionType::Choice;
    s.choices = {"on", "off"};
    return bind<bool>(
        std::move(s), memberAccess(member),
        [](bool v) -> OptionValue { return std::string(v ? "on" : "off"); },
        [](const OptionValue& v) { return std::get<std::string>(v) == "on"; });
  }
  /// An enum with a name table (EnumNames): its names are the choices.
  template <NamedEnum E, class Access>
  OptionSet& choice(std::string name, Access access, std::string help) {
    OptionSpec s = spec(std::move(name), std::move(help));
    s.type = OptionType::Choice;
    s.choices = enumChoices<E>();
    return bind<E>(
        std::move(s), access, [](E v) -> OptionValue { return enumName(v); },
        [](const OptionValue& v) { return *enumFromName<E>(std::get<std::string>(v)); });
  }
  template <NamedEnum E>
  OptionSet& choice(std::string name, E T::*member, std::string help) {
    return choice<E>(std::move(name), memberAccess(member), std::move(help));
  }
  /// A string among `choices` ("" among them where none is a choice).
  template <class Access>
  OptionSet& choice(std::string name, Access access, std::vector<std::string> choices,
                    std::string help) {
    OptionSpec s = spec(std::move(name), std::move(help));
    s.type = OptionType::Choice;
    s.choices = std::move(choices);
    return bindString(std::move(s), access);
  }
  OptionSet& choice(std::string name, std::string T::*member, std::vector<std::string> choices,
                    std::string help) {
    return choice(std::move(name), memberAccess(member), std::move(choices), std::move(help));
  }
  /// Any string (a file name).
  OptionSet& text(std::string name, std::string T::*member, std::string help) {
    OptionSpec s = spec(std::move(name), std::move(help));
    s.type = OptionType::Text;
    return bindString(std::move(s), memberAccess(member));
  }
  /// An option of the core registry (its name, help, range or choices) bound to a field;
  /// `note` is added to its help.
  template <class V, class Access>
  OptionSet& shared(const std::string& name, Access access, const std::string& note = "") {
    const OptionSpec& core = optionSpec(name);
    const std::string help = note.empty() ? core.help : core.help + "; " + note;
    if constexpr (NamedEnum<V>) {
      choice<V>(name, access, help);
    } else if constexpr (std::is_same_v<V, std::string>) {
      choice(name, access, core.choices, help);
    } else {
      number<V>(name, access, core.min, core.max, help);
    }
    options_.back().spec.field = core.field;
    return *this;
  }
  template <class V>
  OptionSet& shared(const std::string& name, V T::*member, const std::string& note = "") {
    return shared<V>(name, memberAccess(member), note);
  }

  /// The JSON field (and Python keyword) of the option added last, when it is not its name
  /// with '_' for '-'.
  OptionSet& field(std::string jsonField) {
    options_.back().spec.field = std::move(jsonField);
    return *this;
  }

  /// Every option of `inner`, bound to the member of T that holds a U.
  template <class U>
  OptionSet& nest(U T::*member, const OptionSet<U>& inner) {
    const T fresh{};
    for (const BoundOption<U>& o : inner.options()) {
      BoundOption<T> b;
      b.spec = o.spec;
      b.get = [member, get = o.get](const T& t) { return get(t.*member); };
      b.set = [member, set = o.set](T& t, const OptionValue& v) { set(t.*member, v); };
      b.defaultValue = b.get(fresh);
      options_.push_back(std::move(b));
    }
    return *this;
  }

  const std::vector<BoundOption<T>>& options() const { return options_; }
  /// The option of that command-line name or JSON field, or null.
  const BoundOption<T>* find(std::string_view nameOrField) const {
    for (const BoundOption<T>& o : options_)
      if (o.spec.name == nameOrField || o.spec.field == nameOrField) return &o;
    return nullptr;
  }
  /// The option of that name or field; InputError "WHERE: unknown option NAME (did you mean
  /// ...?)" when there is none.
  const BoundOption<T>& require(const std::string& nameOrField, const std::string& where) const {
    if (const BoundOption<T>* o = find(nameOrField)) return *o;
    throw InputError(fmt::format("{}: no option \"{}\"{}", where, nameOrField,
                                 didYouMean(nameOrField, fields())));
  }
  std::vector<std::string> fields() const {
    std::vector<std::string> out;
    for (const BoundOption<T>& o : options_) out.push_back(o.spec.field);
    return out;
  }
  std::vector<OptionSpec> specs() const {
    std::vector<OptionSpec> out;
    for (const BoundOption<T>& o : options_) out.push_back(o.spec);
    return out;
  }
  /// Checks the value and sets the field.
  void assign(T& target, const BoundOption<T>& o, const OptionValue& v,
              const std::string& label) const {
    checkOptionValue(o.spec, v, label);
    o.set(target, v);
  }

 private:
  template <class V>
  static auto memberAccess(V T::*member) {
    return [member](T& t) -> V& { return t.*member; };
  }
  OptionSpec spec(std::string name, std::string help) const {
    OptionSpec s;
    s.field = name;
    for (char& c : s.field)
      if (c == '-') c = '_';
    s.name = std::move(name);
    s.help = std::move(help);
    s.group = group_;
    return s;
  }
  template <class V, class Access, class ToValue, class FromValue>
  OptionSet& bind(OptionSpec s, Access access, ToValue to, FromValue from) {
    BoundOption<T> b;
    b.spec = std::move(s);
    // Reading goes through the same accessor as writing: it does not modify the field.
    b.get = [access, to](const T& t) { return to(static_cast<V>(access(const_cast<T&>(t)))); };
    b.set = [access, from](T& t, const OptionValue& v) { access(t) = from(v); };
    b.defaultValue = b.get(T{});
    options_.push_back(std::move(b));
    return *this;
  }
  template <class Access>
  OptionSet& bindString(OptionSpec s, Access access) {
    return bind<std::string>(
        std::move(s), access, [](const std::string& v) -> OptionValue { return v; },
        [](const OptionValue& v) { return std::get<std::string>(v); });
  }

  std::string group_;
  std::vector<BoundOption<T>> options_;
};

}  // namespace headstart
