// Policies by name: the heuristics and the learned policies with their shipped models.
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>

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

namespace {

// Loaded models, kept while their file is unchanged (same modification time and size):
// loading checks the file in a forked child and reads the archive, about 25 ms at 10 x 20,
// which a method called again and again (bench, Python, evaluate) would pay on every call.
struct CachedModel {
  fs::file_time_type modified;
  std::uintmax_t size = 0;
  std::shared_ptr<const GnnPolicy> policy;
};

std::shared_ptr<const GnnPolicy> loadCached(const std::string& path) {
  static std::mutex mutex;
  static std::map<std::string, CachedModel> cache;
  std::error_code ec;
  const fs::file_time_type modified = fs::last_write_time(path, ec);
  const std::uintmax_t size = ec ? 0 : fs::file_size(path, ec);
  if (ec) return GnnPolicy::load(path);  // let the loader name what is wrong
  const std::string key = fs::absolute(path).lexically_normal().string();
  {
    const std::lock_guard lock(mutex);
    const auto it = cache.find(key);
    if (it != cache.end() && it->second.modified == modified && it->second.size == size)
      return it->second.policy;
  }
  std::shared_ptr<const GnnPolicy> loaded = GnnPolicy::load(path);
  const std::lock_guard lock(mutex);
  if (cache.size() >= 16) cache.erase(cache.begin());
  cache[key] = {modified, size, loaded};
  return loaded;
}

// A cached model behind its own Policy object.
class SharedModelPolicy : public Policy {
 public:
  explicit SharedModelPolicy(std::shared_ptr<const GnnPolicy> p) : p_(std::move(p)) {}
  std::string name() const override { return p_->name(); }
  Schedule schedule(const Instance& instance) const override { return p_->schedule(instance); }

 private:
  std::shared_ptr<const GnnPolicy> p_;
};

}  // namespace

std::shared_ptr<const GnnPolicy> sharedModel(const std::string& path) {
  return loadCached(path);
}

std::unique_ptr<Policy> makePolicy(const std::string& name, const std::string& modelPath) {
  if (auto h = makeHeuristicPolicy(name)) return h;
  if (!isLearnedPolicy(name)) return nullptr;
  return std::make_unique<SharedModelPolicy>(
      loadCached(modelPath.empty() ? findShippedModel(name) : modelPath));
}

std::vector<std::string> policyNames() {
  std::vector<std::string> names = heuristicPolicyNames();
  names.push_back("bc");
  names.push_back("bcrl");
  return names;
}

}  // namespace headstart
