// Linked into every test program: when all of its tests passed, the scratch folders they made
// under the temporary directory ("headstart-*-PID[-...]", PID this process's) are removed, so
// a run of the suite leaves nothing behind; after a failure they stay for inspection.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace {

class ScratchCleanup : public ::testing::EmptyTestEventListener {
  void OnTestProgramEnd(const ::testing::UnitTest& unit) override {
    if (!unit.Passed()) return;
    namespace fs = std::filesystem;
    const std::string pid = std::to_string(::getpid());
    std::error_code ec;
    const fs::path tmp = fs::temp_directory_path(ec);
    if (ec) return;
    for (fs::directory_iterator it(tmp, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (name.rfind("headstart-", 0) != 0) continue;
      // The pid as a whole dash-separated field.
      const auto at = name.find("-" + pid);
      if (at == std::string::npos) continue;
      const auto after = at + 1 + pid.size();
      if (after != name.size() && name[after] != '-') continue;
      std::error_code ignored;
      fs::remove_all(it->path(), ignored);
    }
  }
};

const bool registered = [] {
  ::testing::UnitTest::GetInstance()->listeners().Append(new ScratchCleanup);
  return true;
}();

}  // namespace
