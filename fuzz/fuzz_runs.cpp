// libFuzzer target: runs.jsonl text, then the summary and its markdown on whatever was
// accepted. Errors must be InputErrors: a line of the wrong shape must never reach the
// summary as a library exception or a crash.
#include <cstddef>
#include <cstdint>
#include <string>

#include "headstart/bench/bench.hpp"
#include "headstart/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto runs = headstart::parseRuns(text, "runs.jsonl");
    const auto summary = headstart::summarizeRuns(runs);
    const std::string md = headstart::summaryMarkdown(summary);
    if (!runs.empty() && md.empty()) __builtin_trap();
  } catch (const headstart::InputError&) {
  }
  return 0;
}
