// libFuzzer target: schedule files for a fixed instance, then the validator on whatever was
// accepted. Errors must be InputErrors; the validator must never crash.
#include <cstddef>
#include <cstdint>
#include <string>

#include "headstart/core/error.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/json_reader.hpp"
#include "headstart/schedule/validator.hpp"
#include "yard_instance.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const headstart::Instance inst = headstart::instanceFromJson(
      headstart::parseJson(headstart::fuzz::kYardInstance, "yard"), "yard");
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto doc = headstart::parseJson(text, "fuzz");
    const headstart::Schedule s = headstart::scheduleTasksFromJson(
        doc.is_object() && doc.contains("tasks") ? doc["tasks"] : doc, inst, "tasks");
    const auto report = headstart::validateSchedule(inst, s);
    const auto score = headstart::qualityScore(inst, report);
    if (report.numFeasible < 0 || report.numFeasible > inst.numTasks()) __builtin_trap();
    if (report.feasible != (report.numFeasible == inst.numTasks())) __builtin_trap();
    (void)score;
  } catch (const headstart::InputError&) {
  }
  return 0;
}
