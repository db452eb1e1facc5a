// Policies by name: the heuristics and the learned policies with their shipped models.
#include <cstdlib>
#include <filesystem>

#include "headstart/core/error.hpp"
#include "headstart/learn/gnn_policy.hpp"

#ifndef HEADSTART_SOURCE_MODELS_DIR
#define HEADSTART_SOURCE_MODELS_DIR ""
#endif
#ifndef HEADSTART_INSTALL_MODELS_DIR
#define HEADSTART_INSTALL_MODELS_DIR ""
#endif

namespace headstart {

namespace fs = std::filesystem;

bool isLearnedPolicy(const std::string& name) {
  return name == "bc" || name == "bcrl";
}

std::string findShippedModel(const std::string& name) {
  const std::string file = name + ".pt";
  std::vector<std::string> tried;
  if (const char* env = std::getenv("HEADSTART_MODELS"); env && *env) {
    const fs::path p = fs::path(env) / file;
    if (fs::exists(p)) return p.string();
    tried.push_back(p.string());
  }
  for (const char* dir : {HEADSTART_SOURCE_MODELS_DIR, HEADSTART_INSTALL_MODELS_DIR}) {
    if (!*dir) continue;
    const fs::path p = fs::path(dir) / file;
    if (fs::exists(p)) return p.string();
    tried.push_back(p.string());
  }
  std::string where;
  for (const auto& t : tried) where += (where.empty() ? "" : ", ") + t;
  throw InputError("model " + name + ": no model file found (looked for " + where +
                   "; set HEADSTART_MODELS or pass --model FILE)");
}

std::unique_ptr<Policy> makePolicy(const std::string& name, const std::string& modelPath) {
  if (auto h = makeHeuristicPolicy(name)) return h;
  if (!isLearnedPolicy(name)) return nullptr;
  return GnnPolicy::load(modelPath.empty() ? findShippedModel(name) : modelPath);
}

std::vector<std::string> policyNames() {
  std::vector<std::string> names = heuristicPolicyNames();
  names.push_back("bc");
  names.push_back("bcrl");
  return names;
}

}  // namespace headstart
