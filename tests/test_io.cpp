// The instance format: write then read is lossless; bad files name the field (and the line).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fixtures.hpp"
#include "headstart/core/error.hpp"
#include "headstart/gen/generator.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/json_reader.hpp"
#include "headstart/io/schedule_json.hpp"

using namespace headstart;
using ::testing::HasSubstr;

namespace {
std::string errorOfText(const std::string& text) {
  try {
    instanceFromJson(parseJson(text, "bad.json"), "bad.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}
nlohmann::json smallDoc() {
  return instanceToJson(headstart::test::plannedSmall());
}
}  // namespace

class RoundTrip : public ::testing::TestWithParam<int> {};

TEST_P(RoundTrip, WriteThenReadIsLossless) {
  const GeneratedInstance g = generateWithWitness(headstart::test::paramsOfSize(5, 10), GetParam());
  const Instance& original = g.instance;
  const std::string text = instanceToText(original, &g.witness);
  const InstanceFile file = instanceFileFromJson(parseJson(text, "mem"), "mem");
  const Instance& back = file.instance;
  EXPECT_EQ(instanceToText(back, file.witness ? &*file.witness : nullptr), text);
  EXPECT_EQ(back.fingerprint(), original.fingerprint());
  for (int i = 0; i < original.numAgents(); ++i)
    for (int j = 0; j < original.numTasks(); ++j) {
      EXPECT_EQ(back.travelFromStart(i, j), original.travelFromStart(i, j));
      for (int k = 0; k < original.numTasks(); ++k)
        EXPECT_EQ(back.travelBetween(i, j, k), original.travelBetween(i, j, k));
    }
  ASSERT_TRUE(file.witness.has_value());
  EXPECT_EQ(*file.witness, g.witness);
  // Without the member the file reads as the same instance, without a witness.
  const InstanceFile bare = instanceFileFromJson(parseJson(instanceToText(original), "m"), "m");
  EXPECT_FALSE(bare.witness);
  EXPECT_EQ(bare.instance.fingerprint(), original.fingerprint());
}
INSTANTIATE_TEST_SUITE_P(Seeds, RoundTrip, ::testing::Values(1, 2, 3, 4, 5));

TEST(InstanceJson, ProvenanceOfAnyShapeIsWrittenBackAsRead) {
  // The known entries typed, the others (and known names of another type) kept as read.
  nlohmann::json doc = smallDoc();
  doc["provenance"] = nlohmann::json::parse(R"({
      "seed": 12, "generator": {"agents": 3, "tasks": 5}, "obstacles_placed": 2,
      "imported_from": "fleet.csv", "travel": "planned", "layout": "as given",
      "operator": {"name": "site 4", "shifts": [1, 2]}, "note": "", "weight": -1.5})");
  const Instance a = instanceFromJson(doc, "mem");
  const Provenance& p = a.data().provenance;
  EXPECT_EQ(p.seed, 12u);
  EXPECT_EQ(p.obstaclesPlaced, 2);
  EXPECT_EQ(p.importedFrom, "fleet.csv");
  EXPECT_EQ(p.other.count("operator"), 1u);
  EXPECT_EQ(instanceToJson(a)["provenance"], doc["provenance"]);
  doc["provenance"] = nlohmann::json::parse(
      R"({"seed": "abc", "obstacles_placed": 1e30, "travel": 4, "generator": [1]})");
  const Instance b = instanceFromJson(doc, "mem");
  EXPECT_FALSE(b.data().provenance.seed);
  EXPECT_EQ(b.data().provenance.other.size(), 4u);
  EXPECT_EQ(instanceToJson(b)["provenance"], doc["provenance"]);
}

TEST(InstanceJson, TruncatedFileNamesTheLine) {
  const std::string text = instanceToText(headstart::test::plannedSmall());
  const std::string cut = text.substr(0, text.size() / 2);
  const auto lines = std::count(cut.begin(), cut.end(), '\n') + 1;
  const std::string e = errorOfText(cut);
  EXPECT_THAT(e, HasSubstr("bad.json:" + std::to_string(lines) + ":"));
  EXPECT_THAT(e, HasSubstr("invalid JSON"));
}

TEST(InstanceJson, WrongTypeNamesTheField) {
  auto doc = smallDoc();
  doc["tasks"][1]["deadline"] = "soon";
  EXPECT_THAT(errorOfText(doc.dump()),
              HasSubstr("bad.json: tasks[1].deadline: expected a number, got string \"soon\""));
}

TEST(InstanceJson, MissingFieldIsNamed) {
  auto doc = smallDoc();
  doc["agents"][0].erase("speed");
  EXPECT_THAT(errorOfText(doc.dump()), HasSubstr("agents[0]: missing required field \"speed\""));
}

TEST(InstanceJson, UnknownTaskInOrderIsNamed) {
  auto doc = smallDoc();
  doc["order"] = {{{"before", "t0"}, {"after", "t9"}, {"wait", 1}}};
  EXPECT_THAT(errorOfText(doc.dump()), HasSubstr("order[0].after: unknown task \"t9\""));
}

TEST(InstanceJson, WrongVersionAndFormatAreRefused) {
  auto doc = smallDoc();
  doc["version"] = 7;
  EXPECT_THAT(errorOfText(doc.dump()), HasSubstr("version: version 7 is not supported"));
  doc = smallDoc();
  doc["format"] = "something-else";
  EXPECT_THAT(errorOfText(doc.dump()), HasSubstr("format: expected \"headstart-instance\""));
}

TEST(InstanceJson, MatrixOfWrongSizeIsNamed) {
  auto doc = smallDoc();
  doc["travel"]["start_distances"].erase(0);
  EXPECT_THAT(errorOfText(doc.dump()), HasSubstr("travel.start_distances: expected 2 rows, got 1"));
}

TEST(InstanceJson, HugeNumberIsNotFinite) {
  auto text = smallDoc().dump();
  const auto pos = text.find("\"speed\":") + 8;
  text.replace(pos, text.find(',', pos) - pos, "1e999");
  EXPECT_THAT(errorOfText(text), HasSubstr("1e999"));
}

TEST(InstanceJson, NullDurationMeansCannotDo) {
  const Instance inst = headstart::test::plannedSmall();
  const auto doc = instanceToJson(inst);
  EXPECT_TRUE(doc["tasks"][1]["durations"][1].is_null());
  EXPECT_FALSE(instanceFromJson(doc, "mem").canDo(1, 1));
}

TEST(ScheduleJson, RoutesAndMachineReadableViolationsAgreeWithTheSchedule) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const GeneratedInstance g = generateWithWitness(test::paramsOfSize(4, 9), 300 + seed);
    const Instance& inst = g.instance;
    // The generator's witness: feasible, so every stop arrives before it starts.
    const Schedule& s = g.witness;
    const nlohmann::json doc = scheduleDocument(inst, s, "witness", nlohmann::json::object());
    ASSERT_EQ(doc["routes"].size(), static_cast<std::size_t>(inst.numAgents()));
    std::size_t stops = 0;
    for (std::size_t i = 0; i < doc["routes"].size(); ++i) {
      const auto& r = doc["routes"][i];
      EXPECT_EQ(r["agent"], inst.agent(static_cast<int>(i)).id);
      double last = -1;
      for (const auto& stop : r["stops"]) {
        ++stops;
        const int k = *inst.taskIndex(stop["task"].get<std::string>());
        EXPECT_EQ(s.tasks[k].agent, static_cast<int>(i));
        EXPECT_DOUBLE_EQ(stop["start"].get<double>(), s.tasks[k].start);
        EXPECT_GE(stop["start"].get<double>(), last);
        last = stop["start"].get<double>();
        EXPECT_GE(stop["wait"].get<double>(), 0.0);
        EXPECT_NEAR(stop["arrival"].get<double>() + stop["wait"].get<double>(),
                    std::max(stop["arrival"].get<double>(), s.tasks[k].start), 1e-9);
        EXPECT_LE(stop["arrival"].get<double>(), s.tasks[k].start + 1e-6);
      }
    }
    EXPECT_EQ(stops, static_cast<std::size_t>(inst.numTasks()));
    EXPECT_TRUE(doc["validation"]["violations"].empty());
    // Late by 7 s: one "late" detail with the amount, beside the text.
    Schedule late = s;
    int k = 0;
    for (int t = 1; t < inst.numTasks(); ++t)
      if (late.tasks[t].finish > late.tasks[k].finish) k = t;  // the last to finish: shifts alone
    const double shift = inst.task(k).deadlineSeconds - late.tasks[k].finish + 7.0;
    late.tasks[k].start += shift;
    late.tasks[k].finish += shift;
    const nlohmann::json bad = validationToJson(inst, late);
    ASSERT_EQ(bad["violations"].size(), 1u) << bad.dump();
    const auto& v = bad["violations"][0];
    EXPECT_EQ(v["task"], inst.task(k).id);
    ASSERT_EQ(v["details"].size(), v["reasons"].size());
    bool sawLate = false;
    for (const auto& d : v["details"])
      if (d["kind"] == "late") {
        sawLate = true;
        EXPECT_NEAR(d["amount"].get<double>(), 7.0, 1e-6);
      }
    EXPECT_TRUE(sawLate) << v.dump();
  }
}
