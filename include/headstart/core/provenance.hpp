// Where a result came from: the commit, the host and the CPU, recorded with every benchmark.
#pragma once

#include <string>

namespace headstart {

struct RunProvenance {
  std::string commit;  ///< git commit of the build (configure time), or "unknown"
  std::string host;
  std::string cpu;  ///< model name from /proc/cpuinfo
  int cores = 0;
};

RunProvenance runProvenance();

}  // namespace headstart
