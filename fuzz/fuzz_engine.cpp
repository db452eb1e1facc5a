// libFuzzer target: bytes become an assignment and per-agent orders for a fixed instance.
// Whenever the timing engine times them, the validator may only object to windows: the
// engine and the validator are independent, so this checks one against the other.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "headstart/io/instance_json.hpp"
#include "headstart/io/json_reader.hpp"
#include "headstart/schedule/timing.hpp"
#include "headstart/schedule/validator.hpp"
#include "yard_instance.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace headstart;
  static const Instance inst = instanceFromJson(parseJson(fuzz::kYardInstance, "yard"), "yard");
  const int A = inst.numAgents(), T = inst.numTasks();
  if (size < static_cast<std::size_t>(2 * T)) return 0;
  std::vector<std::vector<int>> seqs(A);
  std::vector<std::pair<int, int>> keyed;  // (priority, task) per agent
  std::vector<std::vector<std::pair<int, int>>> perAgent(A);
  for (int k = 0; k < T; ++k) perAgent[data[2 * k] % A].push_back({data[2 * k + 1], k});
  for (int i = 0; i < A; ++i) {
    std::sort(perAgent[i].begin(), perAgent[i].end());
    for (auto [p, k] : perAgent[i]) seqs[i].push_back(k);
  }
  for (const OrderHandling mode : {OrderHandling::Respect, OrderHandling::Ignore}) {
    const TimingResult r = timeSequences(inst, seqs, mode);
    if (!r.complete) continue;
    const ValidationReport v = validateSchedule(inst, r.schedule);
    for (const auto& t : v.tasks)
      for (const auto& why : t.reasons) {
        const bool window = why.find("deadline") != std::string::npos;
        const bool order = why.find("before \"") != std::string::npos;
        if (!window && !(mode == OrderHandling::Ignore && order)) __builtin_trap();
      }
  }
  return 0;
}
