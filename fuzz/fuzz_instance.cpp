// libFuzzer target: the instance reader must answer every input with an Instance or an
// InputError, never a crash, a hang or another exception.
#include <cstddef>
#include <cstdint>
#include <string>

#include "headstart/core/error.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/json_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const headstart::Instance inst =
        headstart::instanceFromJson(headstart::parseJson(text, "fuzz"), "fuzz");
    // Whatever was accepted must write and read back to the same text.
    const std::string out = headstart::instanceToText(inst);
    const headstart::Instance back =
        headstart::instanceFromJson(headstart::parseJson(out, "again"), "again");
    if (headstart::instanceToText(back) != out) __builtin_trap();
  } catch (const headstart::InputError&) {
  }
  return 0;
}
