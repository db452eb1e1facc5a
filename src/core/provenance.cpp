#include "headstart/core/provenance.hpp"

#include <unistd.h>

#include <fstream>
#include <thread>

namespace headstart {

namespace detail {
const char* buildCommit();  // generated at build time (cmake/build_commit.cmake)
}  // namespace detail

RunProvenance runProvenance() {
  RunProvenance p;
  p.commit = detail::buildCommit();
  char host[256] = {0};
  if (::gethostname(host, sizeof host - 1) == 0) p.host = host;
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpuinfo, line))
    if (line.rfind("model name", 0) == 0) {
      p.cpu = line.substr(line.find(':') + 2);
      break;
    }
  p.cores = static_cast<int>(std::thread::hardware_concurrency());
  return p;
}

}  // namespace headstart
