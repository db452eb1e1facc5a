// The option registry bound to the fields: every method option round-trips through its text
// (the command line's), JSON and back with the same default; bad values and unknown names are
// refused with the option named and the nearest suggested; the enum tables are one-to-one.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "headstart/bench/bench.hpp"
#include "headstart/core/error.hpp"
#include "headstart/core/names.hpp"
#include "headstart/core/stats.hpp"
#include "headstart/core/stop_reason.hpp"
#include "headstart/gen/generator.hpp"
#include "headstart/io/option_json.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {
namespace {

using ::testing::HasSubstr;

// A valid value of the option other than `current` (a choice's next, a number's end of range
// or a value inside it, a switch flipped, a made-up file name).
OptionValue another(const OptionSpec& s, const OptionValue& current) {
  switch (s.type) {
    case OptionType::Flag:
      return !std::get<bool>(current);
    case OptionType::Text:
      return std::string("some/model.pt");
    case OptionType::Choice: {
      const auto& c = s.choices;
      const auto at = std::find(c.begin(), c.end(), std::get<std::string>(current));
      return c[(static_cast<std::size_t>(at - c.begin()) + 1) % c.size()];
    }
    case OptionType::Integer: {
      const long long v = std::get<long long>(current);
      return static_cast<double>(v) + 1 <= s.max ? v + 1 : v - 1;
    }
    case OptionType::Real: {
      const double v = std::get<double>(current);
      return v + 0.5 <= s.max ? v + 0.5 : (v + s.min) / 2;
    }
  }
  return current;
}

template <class T>
void roundTrips(const OptionSet<T>& set) {
  const T fresh{};
  for (const BoundOption<T>& o : set.options()) {
    const std::string who = o.spec.name;
    // The default is the field's own, and its text reads back as it.
    EXPECT_EQ(o.get(fresh), o.defaultValue) << who;
    T t{};
    o.set(t, parseOptionText(o.spec, optionValueText(o.defaultValue), "--" + who));
    EXPECT_EQ(o.get(t), o.defaultValue) << who;
    // Another value, through text, then JSON, into a fresh struct.
    const OptionValue other = another(o.spec, o.defaultValue);
    ASSERT_NE(other, o.defaultValue) << who;
    T changed{};
    set.assign(changed, o, parseOptionText(o.spec, optionValueText(other), "--" + who), who);
    EXPECT_EQ(o.get(changed), other) << who;
    T back{};
    optionsFromJson(set, optionsToJson(set, changed), back, "test");
    EXPECT_EQ(o.get(back), other) << who;
    // Nothing else moved.
    for (const BoundOption<T>& p : set.options()) {
      if (&p != &o) {
        EXPECT_EQ(p.get(back), p.defaultValue) << who << " moved " << p.spec.name;
      }
    }
  }
}

TEST(Options, EveryMethodOptionRoundTripsWithItsDefault) {
  roundTrips(methodOptions());
  roundTrips(benchOptionSet());
  // Names and fields are unique, so each flag and keyword sets one field.
  std::set<std::string> names, fields;
  for (const auto& o : methodOptions().options()) {
    EXPECT_TRUE(names.insert(o.spec.name).second) << o.spec.name;
    EXPECT_TRUE(fields.insert(o.spec.field).second) << o.spec.field;
    EXPECT_FALSE(o.spec.help.empty()) << o.spec.name;
  }
}

template <class S>
void nestedEverywhere(const OptionSet<S>& stage) {
  for (const auto& o : stage.options()) {
    const auto* inContext = methodOptions().find(o.spec.name);
    const auto* inBench = benchOptionSet().find(o.spec.name);
    ASSERT_TRUE(inContext && inBench) << o.spec.name;
    EXPECT_EQ(inContext->spec.help, o.spec.help);
    EXPECT_EQ(inBench->spec.choices, o.spec.choices);
    EXPECT_EQ(inContext->defaultValue, o.defaultValue) << o.spec.name;
  }
}

TEST(Options, TheStagesOptionsAreTheContextsAndBenchsSame) {
  // A stage's option reaches the context and bench by nesting: the same name, help and range.
  nestedEverywhere(proofOptionSet());
  nestedEverywhere(trustRegionOptionSet());
  nestedEverywhere(predictionOptionSet());
  nestedEverywhere(rolloutOptionSet());
  // bench's folder default for the LNS before the proof is its own (0.5 s), solve's 1 s.
  EXPECT_EQ(benchOptionSet().find("head-start-time")->defaultValue, OptionValue(0.5));
  EXPECT_EQ(methodOptions().find("head-start-time")->defaultValue, OptionValue(1.0));
}

TEST(Options, BadValuesAndUnknownNamesAreRefusedByName) {
  const auto& set = methodOptions();
  auto text = [&](const std::string& field, const std::string& value) {
    return parseOptionText(set.require(field, "test").spec, value, "--" + field);
  };
  EXPECT_THAT([&] { text("hand_off", "cutof"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("(did you mean cutoff?)")));
  EXPECT_THAT(
      [&] { text("time_limit", "nan"); },
      ::testing::ThrowsMessage<InputError>(HasSubstr("--time_limit: NaN is not a finite number")));
  EXPECT_THAT([&] { text("time_limit", "inf"); }, ::testing::Throws<InputError>());
  EXPECT_THAT([&] { text("time_limit", "10s"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("must be a number, not \"10s\"")));
  EXPECT_THAT([&] { text("policy_rollouts", "1.5"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("must be an integer")));
  EXPECT_THAT([&] { text("policy_rollouts", "0"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("in [1, 10000], not 0")));
  EXPECT_THAT([&] { text("lns_iterations", "99999999999999999999"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("must be an integer in")));
  EXPECT_THAT([&] { (void)set.require("tim_limit", "solve"); },
              ::testing::ThrowsMessage<InputError>(
                  HasSubstr("solve: no option \"tim_limit\" (did you mean time_limit?)")));
  MethodContext c;
  EXPECT_THAT(
      [&] {
        optionsFromJson(set, nlohmann::json{{"hand_of", "start"}}, c, "f.json");
      },
      ::testing::ThrowsMessage<InputError>(HasSubstr("did you mean hand_off?")));
  EXPECT_THAT(
      [&] {
        optionsFromJson(set, nlohmann::json{{"gap", "0.1"}}, c, "f.json");
      },
      ::testing::ThrowsMessage<InputError>(HasSubstr("f.json: gap must be a number")));
  EXPECT_THAT(
      [&] {
        optionsFromJson(set, nlohmann::json{{"threads", 2.5}}, c, "f.json");
      },
      ::testing::ThrowsMessage<InputError>(HasSubstr("threads must be an integer")));
  // runMethod checks a context a library caller filled in against the same ranges.
  c.trustRegion.share = 1.5;
  EXPECT_THAT([&] { (void)runMethod("cedf", generateInstance(GeneratorParams{}, 1), c); },
              ::testing::ThrowsMessage<InputError>(
                  HasSubstr("method cedf: trust_region_share must be in [0, 1], not 1.5")));
}

template <class E>
void oneToOne() {
  std::set<std::string> seen;
  for (const auto& [value, name] : EnumNames<E>::table) {
    EXPECT_TRUE(seen.insert(name).second) << name;
    EXPECT_EQ(enumFromName<E>(name), value) << name;
    EXPECT_STREQ(enumName(value), name);
  }
  EXPECT_EQ(enumFromName<E>("no such name"), std::nullopt);
}

TEST(Options, EveryEnumTableIsOneToOne) {
  oneToOne<HandOff>();
  oneToOne<Preprocess>();
  oneToOne<ProofBranching>();
  oneToOne<PredictionMode>();
  oneToOne<StageKind>();
  oneToOne<StopReason>();
  oneToOne<Formulation>();
  oneToOne<MilpObjective>();
  oneToOne<WarmStartMode>();
  oneToOne<SolveStatus>();
}

TEST(Options, EveryRecipeStartsWithItsStartAndEndsAsItsKindSays) {
  for (const MethodInfo& m : methodRegistry()) {
    if (m.kind == MethodKind::Constructive || m.name == "auto") {
      EXPECT_TRUE(m.stages.empty()) << m.name;
      continue;
    }
    ASSERT_FALSE(m.stages.empty()) << m.name;
    EXPECT_EQ(m.stages.front(), StageKind::Start) << m.name;
    // A full MILP ends it, escalated to a second engine when the options ask.
    const bool proves =
        std::find(m.stages.begin(), m.stages.end(), StageKind::Proof) != m.stages.end();
    EXPECT_EQ(proves, m.kind == MethodKind::Exact || m.kind == MethodKind::Pipeline) << m.name;
    if (proves) {
      EXPECT_EQ(m.stages.back(), StageKind::Escalation) << m.name;
    }
    // Stages run in the one order of StageKind.
    EXPECT_TRUE(std::is_sorted(m.stages.begin(), m.stages.end())) << m.name;
  }
}

}  // namespace
}  // namespace headstart

namespace headstart {
namespace {

TEST(Stats, OneMedianEverywhereAndNanWhenEmpty) {
  EXPECT_TRUE(std::isnan(median({})));
  EXPECT_TRUE(std::isnan(mean({})));
  EXPECT_DOUBLE_EQ(median({3, 1, 2}), 2);
  EXPECT_DOUBLE_EQ(median({4, 1, 3, 2}), 2.5);
  EXPECT_DOUBLE_EQ(quantile({0, 10}, 0.25), 2.5);
  EXPECT_DOUBLE_EQ(quantile({5, 1, 9}, 1.0), 9);
  EXPECT_DOUBLE_EQ(stddev({1}), 0);
  EXPECT_DOUBLE_EQ(stddev({1, 3}), std::sqrt(2.0));
}

}  // namespace
}  // namespace headstart
