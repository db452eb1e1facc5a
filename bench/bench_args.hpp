// What the Google Benchmark programs here share: their own `--seed N` taken off the command
// line before Google Benchmark reads the rest.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace headstart::benchargs {

/// Removes `--seed N` from argv (the rest, in order, goes to `rest`); `fallback` without it.
inline std::uint64_t takeSeed(int argc, char** argv, std::vector<char*>& rest,
                              std::uint64_t fallback) {
  std::uint64_t seed = fallback;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seed") == 0 && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
      continue;
    }
    rest.push_back(argv[i]);
  }
  return seed;
}

}  // namespace headstart::benchargs
