#include "headstart/learn/train.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <sstream>

#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/core/option_registry.hpp"
#include "headstart/core/provenance.hpp"
#include "headstart/core/random.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/schedule_json.hpp"
#include "headstart/learn/expert.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/milp/formulation.hpp"
#include "headstart/milp/scheduling_solver.hpp"
#include "headstart/schedule/timing.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/search/lns.hpp"
#include "headstart/world/instance.hpp"
#include "network.hpp"

namespace headstart {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

struct Example {
  std::string name;
  std::unique_ptr<Instance> instance;
  learn::Episode episode;  // the expert's decisions (behaviour cloning only)
  double expertScore = 0;
};

// The data set as a record names it: the folder as given (no absolute path of the training
// machine) and a fingerprint of its instances, in order, so that a copy elsewhere is
// recognised and a changed one is not.
std::string dataFingerprint(const std::vector<Example>& data) {
  std::uint64_t h = 1469598103934665603ull;
  for (const Example& e : data)
    for (const char c : e.name + ":" + e.instance->fingerprint() + ";") {
      h ^= static_cast<unsigned char>(c);
      h *= 1099511628211ull;
    }
  return fmt::format("{:016x}", h);
}
std::string asRecorded(const std::string& path) {
  return fs::path(path).lexically_normal().string();
}

// Train / validation split: a seeded shuffle, the first share for validation.
void split(std::size_t n, double fraction, std::uint64_t seed, std::vector<std::size_t>& train,
           std::vector<std::size_t>& validation) {
  std::vector<std::size_t> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  Rng rng(seed);
  for (std::size_t i = n; i > 1; --i) std::swap(idx[i - 1], idx[rng.below(i)]);
  std::size_t nv = static_cast<std::size_t>(std::lround(fraction * static_cast<double>(n)));
  if (n >= 2)
    nv = std::clamp<std::size_t>(nv, 1, n - 1);
  else
    nv = 0;
  validation.assign(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(nv));
  train.assign(idx.begin() + static_cast<std::ptrdiff_t>(nv), idx.end());
  std::sort(validation.begin(), validation.end());
}

std::vector<Example> loadExamples(const std::string& dir, int maxInstances, bool withExpert) {
  std::vector<ExpertPair> pairs = readExpertFolder(dir);
  if (maxInstances > 0 && static_cast<int>(pairs.size()) > maxInstances)
    pairs.resize(static_cast<std::size_t>(maxInstances));
  std::vector<Example> out;
  for (const ExpertPair& p : pairs) {
    Example e;
    e.name = p.name;
    e.instance = std::make_unique<Instance>(readInstance(p.instancePath));
    if (!e.instance->hasTravel()) throw InputError(p.instancePath + ": travel: missing");
    const ScheduleFile sol = readSchedule(p.solutionPath, *e.instance);
    e.expertScore =
        qualityScore(*e.instance, validateSchedule(*e.instance, sol.schedule)).normalized;
    if (withExpert) {
      std::vector<std::pair<int, int>> decisions;
      try {
        decisions = dispatchDecisions(*e.instance, sol.schedule);
      } catch (const std::invalid_argument& err) {
        throw InputError(p.solutionPath + ": " + err.what());
      }
      e.episode = learn::buildEpisode(*e.instance, decisions);
    }
    out.push_back(std::move(e));
  }
  return out;
}

double greedyScore(learn::PolicyNet& net, const Instance& inst, bool* feasible = nullptr) {
  const Schedule s = learn::replaySchedule(inst, learn::rollout(net, inst, nullptr));
  const ValidationReport v = validateSchedule(inst, s);
  if (feasible) *feasible = v.feasible;
  return qualityScore(inst, v).normalized;
}

}  // namespace

double pipelineGap(const Instance& inst, const Schedule& start, long long iterations) {
  RepairOptions ro;
  ro.sub.timeLimitSeconds = 30;
  ro.timeLimitSeconds = 300;
  const RepairResult r = repairSchedule(inst, start, ro);
  if (!r.schedule) return 1.0;
  const double lb = makespanLowerBound(inst);
  double makespan = validateSchedule(inst, *r.schedule).makespan;
  if (iterations > 0 && makespan > lb + 1e-6) {
    LnsOptions lo;
    lo.timeLimitSeconds = 1e6;
    lo.maxIterations = iterations;
    lo.seed = 1;
    lo.sub.timeLimitSeconds = 30;
    lo.targetMakespan = lb;
    makespan = improveByLns(inst, *r.schedule, lo).makespan;
  }
  return lb > 0 ? std::clamp((makespan - lb) / lb, 0.0, 1.0) : 0.0;
}

namespace {

// The pipeline's terms of a schedule's reward (RlOptions): whether it is feasible, its
// violation share and, when weighted, its gap after repair and LNS. One place for the
// samples' rewards and the validation measure.
struct PipelineTerms {
  bool feasible = false;
  double violation = 0.0, gap = 0.0;
  double value(const RlOptions& o) const {
    return (feasible ? o.feasibleWeight : 0.0) - o.violationWeight * violation -
           o.pipelineWeight * gap;
  }
};

PipelineTerms pipelineTerms(const RlOptions& o, const Instance& inst, const Schedule& s,
                            const ValidationReport& rep) {
  PipelineTerms t;
  t.feasible = rep.feasible;
  t.violation = violationShare(inst, rep);
  if (o.pipelineWeight > 0) t.gap = pipelineGap(inst, s, o.pipelineIterations);
  return t;
}

// The mean negative log-likelihood per decision with a real choice, and the accuracy.
std::pair<torch::Tensor, double> episodeLoss(learn::PolicyNet& net, const learn::Episode& ep) {
  const learn::EpisodeLogProbs lp = learn::episodeLogProbs(net, ep);
  const double n = std::max(1.0, ep.choices.sum().item<double>());
  const torch::Tensor loss = -(lp.logProb * ep.choices).sum() / n;
  const double correct = (lp.correct.to(torch::kFloat32) * ep.choices).sum().item<double>() / n;
  return {loss, correct};
}

std::string checkpointPath(const std::string& out) {
  return out + ".ckpt";
}

void saveCheckpoint(const std::string& path, learn::PolicyNet& net, torch::optim::Optimizer& opt,
                    const json& state) {
  torch::serialize::OutputArchive archive, weights, optimizer;
  archive.write("state", c10::IValue(state.dump()));
  net->save(weights);
  opt.save(optimizer);
  archive.write("net", weights);
  archive.write("optimizer", optimizer);
  std::ostringstream out;
  archive.save_to(out);
  writeFileAtomic(path, out.str());
}

// Loads a checkpoint into net and optimizer; returns its state, or null when there is none.
json loadCheckpoint(const std::string& path, learn::PolicyNet& net, torch::optim::Optimizer& opt,
                    const json& options) {
  if (!fs::exists(path)) return nullptr;
  torch::serialize::InputArchive archive;
  json state;
  try {
    archive.load_from(path);
    c10::IValue v;
    archive.read("state", v);
    state = json::parse(v.toStringRef());
    torch::serialize::InputArchive weights, optimizer;
    archive.read("net", weights);
    archive.read("optimizer", optimizer);
    net->load(weights);
    opt.load(optimizer);
  } catch (const std::exception& e) {
    throw InputError(path + ": damaged checkpoint (delete it to start over): " +
                     std::string(e.what()).substr(0, 200));
  }
  if (state.value("options", json()) != options)
    throw InputError(path +
                     ": checkpoint of a run with other options (delete it to start over, or use "
                     "the same options)");
  // The checkpoint holds the last weights; the best so far lives only in the model file.
  // Resumed without it, a run that finds nothing better would end with no model at all.
  const std::string model = path.substr(0, path.size() - std::string(".ckpt").size());
  if (!fs::exists(model))
    throw InputError(model + ": missing, but the checkpoint " + path +
                     " resumes a run whose best model was saved there: restore the model file, "
                     "or delete the checkpoint to start over");
  return state;
}

// A finished run drops its checkpoint, but only once its model file is there: the checkpoint
// is the only other copy of the trained weights.
void finishCheckpoint(const std::string& modelPath) {
  if (!fs::exists(modelPath))
    throw std::runtime_error(modelPath + ": no model file was written; the checkpoint " +
                             checkpointPath(modelPath) + " is kept");
  fs::remove(checkpointPath(modelPath));
}

// How a finished model was made, beside it: MODEL.json for MODEL.pt.
void writeSidecar(const std::string& modelPath, const json& doc) {
  writeFileAtomic(fs::path(modelPath).replace_extension(".json").string(), doc.dump(2) + "\n");
}

json provenanceJson() {
  const RunProvenance p = runProvenance();
  return {{"commit", p.commit}, {"host", p.host}, {"cpu", p.cpu}};
}

}  // namespace

BcResult trainBc(const BcOptions& o, const EpochCallback& onEpoch) {
  if (o.out.empty()) throw InputError("--out: missing");
  // The settings as the model's record holds them; the registered ones are checked against
  // the option registry before anything is built.
  const json settings = {{"hidden", o.hidden},
                         {"layers", o.layers},
                         {"epochs", o.epochs},
                         {"patience", o.patience},
                         {"batch", o.batch},
                         {"learning_rate", o.learningRate},
                         {"weight_decay", o.weightDecay},
                         {"validation_fraction", o.validationFraction},
                         {"max_instances", o.maxInstances},
                         {"seed", o.seed}};
  for (const char* key : {"hidden", "layers", "epochs", "patience", "batch", "learning_rate",
                          "weight_decay", "validation_fraction"})
    requireInRange(key, settings.at(key).get<double>(), "train bc");
  requireInRange("threads", o.threads, "train bc");
  setTorchThreads(o.threads);
  torch::manual_seed(o.seed);
  const auto t0 = Clock::now();
  std::vector<Example> data = loadExamples(o.expertDir, o.maxInstances, true);
  std::vector<std::size_t> train, val;
  split(data.size(), o.validationFraction, o.seed, train, val);
  if (train.empty()) throw InputError(o.expertDir + ": too few instances to train on");
  BcResult result;
  result.trainInstances = static_cast<int>(train.size());
  result.validationInstances = static_cast<int>(val.size());
  for (std::size_t v : val)
    result.expertValidationScore += data[v].expertScore / static_cast<double>(val.size());

  learn::PolicyNet net(learn::NetConfig{o.hidden, o.layers});
  torch::optim::Adam opt(net->parameters(),
                         torch::optim::AdamOptions(o.learningRate).weight_decay(o.weightDecay));
  json optionsJson = settings;
  optionsJson["kind"] = "bc";
  optionsJson["expert"] = asRecorded(o.expertDir);
  optionsJson["expert_fingerprint"] = dataFingerprint(data);
  optionsJson["instances"] = data.size();
  int startEpoch = 1, sinceBest = 0;
  double bestScore = -1, bestLoss = 1e300;
  double elapsedBefore = 0;
  if (json st = loadCheckpoint(checkpointPath(o.out), net, opt, optionsJson); !st.is_null()) {
    startEpoch = st.at("epoch").get<int>() + 1;
    sinceBest = st.at("since_best");
    bestScore = st.at("best_score");
    bestLoss = st.at("best_loss");
    result.bestEpoch = st.at("best_epoch");
    elapsedBefore = st.at("seconds");
    for (const json& h : st.at("history"))
      result.history.push_back({h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7]});
    result.resumed = true;
    spdlog::info("train bc: resuming after epoch {}", startEpoch - 1);
  }
  auto seconds = [&] {
    return elapsedBefore + std::chrono::duration<double>(Clock::now() - t0).count();
  };
  for (int epoch = startEpoch; epoch <= o.epochs && sinceBest <= o.patience; ++epoch) {
    if (interruptRequested()) break;
    net->train();
    std::vector<std::size_t> order = train;
    Rng rng(o.seed * 1000003ULL + static_cast<std::uint64_t>(epoch));
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
    double lossSum = 0, accSum = 0;
    for (std::size_t b = 0; b < order.size(); b += static_cast<std::size_t>(o.batch)) {
      opt.zero_grad();
      const std::size_t end = std::min(order.size(), b + static_cast<std::size_t>(o.batch));
      // Each episode's gradient added in turn (as in RL below: one graph in memory at a time).
      for (std::size_t i = b; i < end; ++i) {
        auto [loss, acc] = episodeLoss(net, data[order[i]].episode);
        lossSum += loss.item<double>();
        accSum += acc;
        (loss / static_cast<double>(end - b)).backward();
      }
      torch::nn::utils::clip_grad_norm_(net->parameters(), 1.0);
      opt.step();
    }
    BcEpoch e;
    e.epoch = epoch;
    e.trainLoss = lossSum / static_cast<double>(train.size());
    e.trainAccuracy = accSum / static_cast<double>(train.size());
    net->eval();
    {
      torch::NoGradGuard noGrad;
      int feasible = 0;
      for (std::size_t v : val) {
        auto [loss, acc] = episodeLoss(net, data[v].episode);
        e.validationLoss += loss.item<double>() / static_cast<double>(val.size());
        e.validationAccuracy += acc / static_cast<double>(val.size());
        bool ok = false;
        e.validationScore +=
            greedyScore(net, *data[v].instance, &ok) / static_cast<double>(val.size());
        feasible += ok;
      }
      e.validationFeasible =
          val.empty() ? 0.0 : static_cast<double>(feasible) / static_cast<double>(val.size());
    }
    if (val.empty()) e.validationScore = -e.trainLoss;  // no validation set: follow the loss
    e.seconds = seconds();
    const bool better = e.validationScore > bestScore + 1e-9 ||
                        (e.validationScore > bestScore - 1e-9 && e.validationLoss < bestLoss);
    if (better) {
      bestScore = e.validationScore;
      bestLoss = e.validationLoss;
      result.bestEpoch = epoch;
      sinceBest = 0;
      json training = optionsJson;
      training["best_epoch"] = epoch;
      training["validation_score"] = e.validationScore;
      training["validation_accuracy"] = e.validationAccuracy;
      training["validation_feasible"] = e.validationFeasible;
      training["provenance"] = provenanceJson();
      learn::saveModel(o.out, net, {o.name, training.dump()});
    } else {
      ++sinceBest;
    }
    result.history.push_back(e);
    json history = json::array();
    for (const BcEpoch& h : result.history)
      history.push_back({h.epoch, h.trainLoss, h.trainAccuracy, h.validationLoss,
                         h.validationAccuracy, h.validationScore, h.validationFeasible, h.seconds});
    saveCheckpoint(checkpointPath(o.out), net, opt,
                   {{"options", optionsJson},
                    {"epoch", epoch},
                    {"since_best", sinceBest},
                    {"best_score", bestScore},
                    {"best_loss", bestLoss},
                    {"best_epoch", result.bestEpoch},
                    {"seconds", e.seconds},
                    {"history", history}});
    if (onEpoch) onEpoch(e, better);
  }
  result.seconds = seconds();
  if (!interruptRequested()) {
    json history = json::array();
    for (const BcEpoch& h : result.history)
      history.push_back({{"epoch", h.epoch},
                         {"train_loss", h.trainLoss},
                         {"train_accuracy", h.trainAccuracy},
                         {"validation_loss", h.validationLoss},
                         {"validation_accuracy", h.validationAccuracy},
                         {"validation_score", h.validationScore},
                         {"validation_feasible", h.validationFeasible},
                         {"seconds", h.seconds}});
    writeSidecar(o.out, {{"model", fs::path(o.out).filename().string()},
                         {"options", optionsJson},
                         {"train_instances", result.trainInstances},
                         {"validation_instances", result.validationInstances},
                         {"expert_validation_score", result.expertValidationScore},
                         {"best_epoch", result.bestEpoch},
                         {"seconds", result.seconds},
                         {"provenance", provenanceJson()},
                         {"history", history}});
    finishCheckpoint(o.out);
  }
  return result;
}

RlResult trainRl(const RlOptions& o, const IterationCallback& onIteration) {
  if (o.out.empty()) throw InputError("--out: missing");
  if (o.samples < 2) throw InputError(fmt::format("--samples: {} (at least 2)", o.samples));
  if (o.nodeCap < 1) throw InputError(fmt::format("--node-cap: {} (at least 1)", o.nodeCap));
  setTorchThreads(o.threads);
  torch::manual_seed(o.seed);
  const auto t0 = Clock::now();
  learn::ModelMeta initMeta;
  learn::PolicyNet net = learn::loadModel(o.init, &initMeta);
  std::vector<Example> data = loadExamples(o.expertDir, 0, false);
  std::vector<std::size_t> train, val;
  split(data.size(), o.validationFraction, o.seed, train, val);
  if (train.empty()) throw InputError(o.expertDir + ": too few instances to train on");
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(o.learningRate));
  const json optionsJson = {{"kind", "rl"},
                            {"init", fs::path(o.init).filename().string()},
                            {"expert", asRecorded(o.expertDir)},
                            {"expert_fingerprint", dataFingerprint(data)},
                            {"iterations", o.iterations},
                            {"batch", o.batch},
                            {"samples", o.samples},
                            {"learning_rate", o.learningRate},
                            {"temperature", o.temperature},
                            {"score_weight", o.scoreWeight},
                            {"solver_weight", o.solverWeight},
                            {"time_weight", o.timeWeight},
                            {"node_cap", o.nodeCap},
                            {"solver_time_limit", o.solverTimeLimit},
                            {"feasible_weight", o.feasibleWeight},
                            {"violation_weight", o.violationWeight},
                            {"pipeline_weight", o.pipelineWeight},
                            {"pipeline_iterations", o.pipelineIterations},
                            {"eval_every", o.evalEvery},
                            {"validation_fraction", o.validationFraction},
                            {"seed", o.seed},
                            {"instances", data.size()}};
  RlResult result;
  auto validationScore = [&] {
    torch::NoGradGuard noGrad;
    net->eval();
    double s = 0;
    for (std::size_t v : val) {
      const Instance& inst = *data[v].instance;
      const Schedule g = learn::replaySchedule(inst, learn::rollout(net, inst, nullptr));
      const ValidationReport rep = validateSchedule(inst, g);
      const double value =
          qualityScore(inst, rep).normalized + pipelineTerms(o, inst, g, rep).value(o);
      s += value / static_cast<double>(val.size());
    }
    return s;
  };
  auto saveBest = [&](int iteration, double score) {
    json training = optionsJson;
    training["bc_training"] = json::parse(initMeta.trainingJson, nullptr, false);
    training["best_iteration"] = iteration;
    training["validation_score"] = score;
    training["provenance"] = provenanceJson();
    learn::saveModel(o.out, net, {o.name, training.dump()});
  };
  int startIteration = 1;
  double elapsedBefore = 0;
  if (json st = loadCheckpoint(checkpointPath(o.out), net, opt, optionsJson); !st.is_null()) {
    startIteration = st.at("iteration").get<int>() + 1;
    result.initialValidationScore = st.at("initial_score");
    result.bestValidationScore = st.at("best_score");
    result.bestIteration = st.at("best_iteration");
    elapsedBefore = st.at("seconds");
    for (const json& h : st.at("history"))
      result.history.push_back(
          {h[0], h[1], h[2], h[3], h[4], h[5], h.size() > 6 ? h[6].get<double>() : 0.0,
           h.size() > 7 ? h[7].get<double>() : 0.0, h.size() > 8 ? h[8].get<double>() : 0.0});
    result.resumed = true;
    spdlog::info("train rl: resuming after iteration {}", startIteration - 1);
  } else {
    result.initialValidationScore = result.bestValidationScore = validationScore();
    saveBest(0, result.bestValidationScore);
  }
  auto seconds = [&] {
    return elapsedBefore + std::chrono::duration<double>(Clock::now() - t0).count();
  };
  const bool useSolver = o.solverWeight > 0 || o.timeWeight > 0;
  for (int it = startIteration; it <= o.iterations; ++it) {
    if (interruptRequested()) break;
    Rng rng(o.seed * 2654435761ULL + static_cast<std::uint64_t>(it));
    std::vector<std::size_t> pool = train;
    const std::size_t take = std::min<std::size_t>(pool.size(), static_cast<std::size_t>(o.batch));
    for (std::size_t i = 0; i < take; ++i) std::swap(pool[i], pool[i + rng.below(pool.size() - i)]);
    RlIteration rec;
    rec.iteration = it;
    std::vector<learn::Episode> episodes;
    std::vector<double> advantages;
    bool stopped = false;
    for (std::size_t b = 0; b < take && !stopped; ++b) {
      const Instance& inst = *data[pool[b]].instance;
      std::vector<double> rewards;
      for (int k = 0; k < o.samples; ++k) {
        Rng sampler(rng.next());
        net->eval();
        const auto decisions = learn::rollout(net, inst, &sampler, o.temperature);
        const Schedule s = learn::replaySchedule(inst, decisions);
        const ValidationReport rep = validateSchedule(inst, s);
        const double score = qualityScore(inst, rep).normalized;
        const PipelineTerms terms = pipelineTerms(o, inst, s, rep);
        double effort = 0, timeTerm = 0;
        if (useSolver) {
          MilpSolveOptions mo;
          mo.solverOptions.timeLimitSeconds = o.solverTimeLimit;
          mo.solverOptions.nodeLimit = o.nodeCap;
          mo.solverOptions.seed = 1;
          const WarmStart ws{s, WarmStartMode::Full, "rl"};
          const MilpScheduleResult r = solveSchedulingMilp(inst, mo, &ws);
          if (r.solve.status == SolveStatus::Interrupted) {
            stopped = true;
            break;
          }
          effort = r.solve.status == SolveStatus::Optimal
                       ? std::min(1.0, static_cast<double>(r.solve.nodes) /
                                           static_cast<double>(o.nodeCap))
                       : 1.0;
          timeTerm = std::min(1.0, r.solve.seconds / o.solverTimeLimit);
        }
        const double reward = o.scoreWeight * score - o.solverWeight * effort -
                              o.timeWeight * timeTerm + terms.value(o);
        rewards.push_back(reward);
        rec.meanReward += reward;
        rec.meanScore += score;
        rec.meanEffort += effort;
        rec.meanFeasible += terms.feasible ? 1.0 : 0.0;
        rec.meanPipelineGap += terms.gap;
        rec.meanViolation += terms.violation;
        episodes.push_back(learn::buildEpisode(inst, decisions));
      }
      if (stopped) break;
      const double mean = std::accumulate(rewards.begin(), rewards.end(), 0.0) /
                          static_cast<double>(rewards.size());
      for (double r : rewards) advantages.push_back(r - mean);
    }
    if (stopped || interruptRequested()) break;
    const double n = static_cast<double>(episodes.size());
    rec.meanReward /= n;
    rec.meanScore /= n;
    rec.meanEffort /= n;
    rec.meanFeasible /= n;
    rec.meanPipelineGap /= n;
    rec.meanViolation /= n;
    double sd = 0;
    for (double a : advantages) sd += a * a / n;
    sd = std::sqrt(sd);
    net->train();
    opt.zero_grad();
    if (sd > 1e-9) {
      // One episode's graph at a time, its gradient added to the others' (the gradient of
      // the sum): at 50 x 500 a training holding the batch's 8 graphs together had reached
      // 12.5 GB when two side by side ran out of 24 GiB; one at a time it peaks at 7.1 GB.
      for (std::size_t e = 0; e < episodes.size(); ++e) {
        const learn::EpisodeLogProbs lp = learn::episodeLogProbs(net, episodes[e]);
        const double steps = std::max(1.0, episodes[e].choices.sum().item<double>());
        const torch::Tensor loss =
            -(advantages[e] / sd) * (lp.logProb * episodes[e].choices).sum() / (steps * n);
        loss.backward();
      }
      torch::nn::utils::clip_grad_norm_(net->parameters(), 1.0);
      opt.step();
    }
    if (o.evalEvery > 0 && (it % o.evalEvery == 0 || it == o.iterations)) {
      rec.validationScore = validationScore();
      if (rec.validationScore > result.bestValidationScore + 1e-9) {
        result.bestValidationScore = rec.validationScore;
        result.bestIteration = it;
        saveBest(it, rec.validationScore);
      }
    }
    rec.seconds = seconds();
    result.history.push_back(rec);
    json history = json::array();
    for (const RlIteration& h : result.history)
      history.push_back({h.iteration, h.meanReward, h.meanScore, h.meanEffort, h.validationScore,
                         h.seconds, h.meanFeasible, h.meanPipelineGap, h.meanViolation});
    saveCheckpoint(checkpointPath(o.out), net, opt,
                   {{"options", optionsJson},
                    {"iteration", it},
                    {"initial_score", result.initialValidationScore},
                    {"best_score", result.bestValidationScore},
                    {"best_iteration", result.bestIteration},
                    {"seconds", rec.seconds},
                    {"history", history}});
    if (onIteration) onIteration(rec);
  }
  result.seconds = seconds();
  if (!interruptRequested()) {
    json history = json::array();
    for (const RlIteration& h : result.history) {
      json e = {{"iteration", h.iteration},         {"mean_reward", h.meanReward},
                {"mean_sample_score", h.meanScore}, {"mean_effort", h.meanEffort},
                {"mean_feasible", h.meanFeasible},  {"seconds", h.seconds}};
      if (o.pipelineWeight > 0) e["mean_pipeline_gap"] = h.meanPipelineGap;
      if (o.violationWeight > 0) e["mean_violation"] = h.meanViolation;
      if (h.validationScore >= 0) e["validation_score"] = h.validationScore;
      history.push_back(e);
    }
    writeSidecar(o.out, {{"model", fs::path(o.out).filename().string()},
                         {"options", optionsJson},
                         {"initial_validation_score", result.initialValidationScore},
                         {"best_validation_score", result.bestValidationScore},
                         {"best_iteration", result.bestIteration},
                         {"seconds", result.seconds},
                         {"provenance", provenanceJson()},
                         {"history", history}});
    finishCheckpoint(o.out);
  }
  return result;
}

}  // namespace headstart
