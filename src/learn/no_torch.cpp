// The learned policies in a build without libtorch (HEADSTART_WITH_TORCH=OFF, e.g. the
// clang fuzzing build, where torch 1.13's headers do not compile): every entry point says so.
#include "headstart/core/error.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/learn/hood_selector.hpp"
#include "headstart/learn/train.hpp"

namespace headstart {

namespace {
[[noreturn]] void noTorch() {
  throw InputError(
      "this build of headstart has no libtorch support (configured with "
      "HEADSTART_WITH_TORCH=OFF): the learned policies and training are unavailable");
}
}  // namespace

struct GnnPolicy::Impl {};

GnnPolicy::GnnPolicy(std::unique_ptr<Impl> impl, std::string path)
    : impl_(std::move(impl)), path_(std::move(path)) {}
GnnPolicy::~GnnPolicy() = default;
std::unique_ptr<GnnPolicy> GnnPolicy::load(const std::string&) {
  noTorch();
}
std::string GnnPolicy::name() const {
  noTorch();
}
Schedule GnnPolicy::schedule(const Instance&) const {
  noTorch();
}
Schedule GnnPolicy::sample(const Instance&, std::uint64_t, double) const {
  noTorch();
}
AssignmentPrediction GnnPolicy::predictAssignments(const Instance&, int, std::uint64_t,
                                                   double) const {
  noTorch();
}
AssignmentPrediction GnnPolicy::predictSoftmax(const Instance&) const {
  noTorch();
}
BestRollout GnnPolicy::bestRollout(const Instance&, int, std::uint64_t, double,
                                   const std::function<bool(double)>&, int,
                                   const std::function<bool(double)>&) const {
  noTorch();
}
std::string GnnPolicy::trainingJson() const {
  noTorch();
}
void setTorchThreads(int) {}
std::string torchVersion() {
  return "no libtorch";
}
BcResult trainBc(const BcOptions&, const EpochCallback&) {
  noTorch();
}
RlResult trainRl(const RlOptions&, const IterationCallback&) {
  noTorch();
}
struct HoodSelector::Impl {};
HoodSelector::HoodSelector(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
HoodSelector::~HoodSelector() = default;
std::shared_ptr<const HoodSelector> HoodSelector::load(const std::string&) {
  noTorch();
}
std::string HoodSelector::name() const {
  noTorch();
}
std::string HoodSelector::trainingJson() const {
  noTorch();
}
std::vector<float> HoodSelector::scores(const Instance&, const Schedule&) const {
  noTorch();
}
NeighbourhoodChooser HoodSelector::chooser(const Instance&, double) const {
  noTorch();
}
HoodTrainResult trainHoodSelector(const HoodTrainOptions&,
                                  const std::function<void(const HoodEpoch&, bool)>&) {
  noTorch();
}

}  // namespace headstart
