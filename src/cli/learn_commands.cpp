// expert, train, evaluate: the data, the training and the comparison of the learned policies.
#include <spdlog/spdlog.h>

#include <fmt/format.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <thread>

#include "commands.hpp"
#include "headstart/bench/evaluate.hpp"
#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/core/parallel.hpp"
#include "headstart/core/progress.hpp"
#include "headstart/core/provenance.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/io/schedule_json.hpp"
#include "headstart/learn/expert.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/learn/hood_selector.hpp"
#include "headstart/learn/train.hpp"
#include "headstart/methods/method.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/world/instance.hpp"
#include "options.hpp"

namespace headstart::cli {

namespace fs = std::filesystem;
using nlohmann::json;

Command addExpert(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "expert",
      "expert data for behaviour cloning: the exact solver's best schedules, or a search "
      "method's (long LNS runs)");
  struct Opts {
    InstanceSource source;
    std::string out, formulation = "strong";
    ExpertOptions expert;
  };
  auto o = std::make_shared<Opts>();
  o->expert.jobs = std::max(1u, std::thread::hardware_concurrency());
  addInstanceSourceOptions(cmd, o->source);
  addRegistered(cmd, "time-limit", o->expert.milp.solverOptions.timeLimitSeconds, "per instance");
  std::vector<std::string> methods = {"milp"};
  for (auto k : {MethodKind::Search, MethodKind::Pipeline})
    for (const auto& m : methodNames(k)) methods.push_back(m);
  cmd->add_option("--method", o->expert.method,
                  "where the expert schedules come from: milp (the full MILP), or a search "
                  "method or pipeline (" +
                      fmt::format("{}", fmt::join(methods.begin() + 1, methods.end(), ", ")) +
                      ") run for --time-limit per instance; use lns where the MILP finds "
                      "nothing (20 x 100 and up)")
      ->check(CLI::IsMember(methods))
      ->capture_default_str();
  cmd->add_option("--warm-start", o->expert.startMethod,
                  "the start of a search --method: a constructive method (" +
                      fmt::format("{}", fmt::join(methodNames(MethodKind::Constructive), ", ")) +
                      "; default cedf)");
  cmd->add_option("--lns-seed", o->expert.seed, "seed of a search --method's LNS")
      ->capture_default_str();
  addRegistered(cmd, "solver", o->expert.milp.solver);
  addRegistered(cmd, "formulation", o->formulation);
  addRegistered(cmd, "solver-seed", o->expert.milp.solverOptions.seed);
  addRegistered(cmd, "jobs", o->expert.jobs,
                "one solver thread each (default: the cores; 1 under mpirun)");
  cmd->add_option("--out", o->out,
                  "output folder: instances/, solutions/ (one schedule file per instance, with "
                  "status and gap), expert.json")
      ->required();
  return [o, cmd] {
    installInterruptHandlers();
    if (o->source.generate == 0 && o->source.dir.empty())
      throw InputError("expert: give --instances DIR or --generate N");
    o->expert.outDir = o->out;
    o->expert.milp.formulation = *formulationFromString(o->formulation);
    if (parallelSize() > 1 && cmd->count("--jobs") == 0) o->expert.jobs = 1;
    if (parallelRank() == 0 || o->source.generate == 0)
      o->expert.instancePaths = resolveInstances(o->source, o->out);
    if (o->source.generate > 0 && parallelSize() > 1) {
      parallelBarrier();  // rank 0 generated them
      if (parallelRank() != 0) o->expert.instancePaths = resolveInstances(o->source, o->out);
    }
    const ExpertSummary s = runExpert(o->expert);
    if (parallelRank() == 0)
      std::cout << fmt::format(
          "expert: {} instances, {} solved now, {} already solved; {} proven optimal, {} "
          "without a schedule\nwrote {}\n",
          s.instances, s.solvedNow, s.skipped, s.proven, s.failed,
          (fs::path(o->out) / "expert.json").string());
    return interruptRequested() ? interruptExitCode() : 0;
  };
}

namespace {

// The options of `train bc`, each bound to its field of `o`.
void addBcOptions(CLI::App& b, BcOptions& o) {
  b.add_option("--expert", o.expertDir, "expert folder (from `headstart expert`)")->required();
  b.add_option("--out", o.out, "model file to write (.pt); checkpoint beside it (.pt.ckpt)")
      ->required();
  b.add_option("--name", o.name, "the policy's name stored in the model")->capture_default_str();
  addRegistered(&b, "hidden", o.hidden);
  addRegistered(&b, "layers", o.layers);
  addRegistered(&b, "epochs", o.epochs);
  addRegistered(&b, "patience", o.patience);
  addRegistered(&b, "batch", o.batch);
  addRegistered(&b, "lr", o.learningRate);
  addRegistered(&b, "weight-decay", o.weightDecay);
  addRegistered(&b, "validation", o.validationFraction);
  b.add_option("--max-instances", o.maxInstances, "use only the first N instances (0: all)")
      ->check(CLI::Range(0, 10000000))
      ->capture_default_str();
  b.add_option("--seed", o.seed, "seed of initialisation, split and shuffling")
      ->capture_default_str();
  addRegistered(&b, "threads", o.threads, "torch's here");
}

// The options of `train rl`, each bound to its field of `o`.
void addRlOptions(CLI::App& r, RlOptions& o) {
  r.add_option("--init", o.init, "model to start from (the BC model)")->required();
  r.add_option("--expert", o.expertDir, "expert folder: its instances are trained on")->required();
  r.add_option("--out", o.out, "model file to write (.pt); checkpoint beside it")->required();
  r.add_option("--name", o.name, "the policy's name stored in the model")->capture_default_str();
  r.add_option("--iterations", o.iterations, "policy-gradient steps")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  addRegistered(&r, "batch", o.batch);
  r.add_option("--samples", o.samples, "sampled schedules per instance (baseline: their mean)")
      ->check(CLI::Range(2, 1024))
      ->capture_default_str();
  addRegistered(&r, "lr", o.learningRate);
  r.add_option("--temperature", o.temperature, "sampling temperature")
      ->check(CLI::Range(0.01, 100.0))
      ->capture_default_str();
  r.add_option("--score-weight", o.scoreWeight, "weight of the quality score (eq. 1, normalised)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  r.add_option("--solver-weight", o.solverWeight,
               "weight of the solver effort: min(nodes, cap)/cap of CBC warm-started from the "
               "schedule, 1 if not proven within the caps (0: no solver in the loop)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  r.add_option("--time-weight", o.timeWeight,
               "weight of the solver's wall-clock time / its time limit (the paper's R_time; "
               "noisy)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  r.add_option("--node-cap", o.nodeCap, "solver node cap of the effort measure")
      ->check(CLI::Range(1, 100000000))
      ->capture_default_str();
  r.add_option("--solver-time-limit", o.solverTimeLimit, "solver time cap per reward, seconds")
      ->check(CLI::Range(0.1, 1e5))
      ->capture_default_str();
  r.add_option("--feasible-weight", o.feasibleWeight,
               "reward for a sampled schedule feasible as it stands (repair has nothing to do)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  r.add_option("--violation-weight", o.violationWeight,
               "weight of the sampled schedule's violations: their amounts (seconds late, "
               "early, out of order) summed over the latest deadline, at most 1")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  r.add_option("--pipeline-weight", o.pipelineWeight,
               "weight of the pipeline's gap: the relative gap to the makespan lower bound that "
               "repair and --pipeline-iterations node-capped LNS sub-MILPs reach from the "
               "schedule (deterministic; 1 if repair fails)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  r.add_option("--pipeline-iterations", o.pipelineIterations,
               "LNS sub-MILPs of the pipeline's gap (0: repair only)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  r.add_option("--eval-every", o.evalEvery, "greedy validation every N iterations (best kept)")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  r.add_option("--validation", o.validationFraction, "share of instances held out")
      ->check(CLI::Range(0.0, 0.9))
      ->capture_default_str();
  r.add_option("--seed", o.seed, "seed of split and sampling")->capture_default_str();
  addRegistered(&r, "threads", o.threads, "torch's here");
}

// `train bc`: the epochs as they end, then the best.
int runBc(const BcOptions& o) {
  std::cout << "epoch  train-loss  train-acc  val-loss  val-acc  val-score  val-feasible  time\n";
  const BcResult res = trainBc(o, [](const BcEpoch& e, bool best) {
    std::cout << fmt::format(
        "{:5}  {:10.4f}  {:9.3f}  {:8.4f}  {:7.3f}  {:9.4f}  {:12.2f}  {:5.0f}s{}\n", e.epoch,
        e.trainLoss, e.trainAccuracy, e.validationLoss, e.validationAccuracy, e.validationScore,
        e.validationFeasible, e.seconds, best ? "  *" : "");
    std::cout.flush();
  });
  if (interruptRequested()) {
    std::cout << "interrupted: the checkpoint " << o.out << ".ckpt resumes the run\n";
    return interruptExitCode();
  }
  const auto best = std::find_if(res.history.begin(), res.history.end(),
                                 [&](const BcEpoch& e) { return e.epoch == res.bestEpoch; });
  std::cout << fmt::format(
      "bc: {} training and {} validation instances, {:.0f} s; best epoch {}: validation "
      "accuracy {:.3f}, score {:.4f} (expert {:.4f}), {:.0f}% feasible\nwrote {}\n",
      res.trainInstances, res.validationInstances, res.seconds, res.bestEpoch,
      best == res.history.end() ? 0.0 : best->validationAccuracy,
      best == res.history.end() ? 0.0 : best->validationScore, res.expertValidationScore,
      best == res.history.end() ? 0.0 : 100 * best->validationFeasible, o.out);
  return 0;
}

// `train rl`: the iterations as they end, then the best.
int runRl(const RlOptions& o) {
  std::cout << "iteration  reward  sample-score  feasible  violation  effort  gap     val-score  "
               "time\n";
  const RlResult res = trainRl(o, [](const RlIteration& it) {
    std::cout << fmt::format(
        "{:9}  {:6.4f}  {:12.4f}  {:8.2f}  {:9.4f}  {:6.3f}  {:6.4f}  {:>9}  {:5.0f}s\n",
        it.iteration, it.meanReward, it.meanScore, it.meanFeasible, it.meanViolation, it.meanEffort,
        it.meanPipelineGap,
        it.validationScore < 0 ? std::string("-") : fmt::format("{:.4f}", it.validationScore),
        it.seconds);
    std::cout.flush();
  });
  if (interruptRequested()) {
    std::cout << "interrupted: the checkpoint " << o.out << ".ckpt resumes the run\n";
    return interruptExitCode();
  }
  std::cout << fmt::format(
      "rl: {:.0f} s; validation score {:.4f} at the start, best {:.4f} (iteration {})\nwrote "
      "{}\n",
      res.seconds, res.initialValidationScore, res.bestValidationScore, res.bestIteration, o.out);
  return 0;
}

// `train hoods`: the neighbourhood selector's options.
void addHoodTrainOptions(CLI::App& h, HoodTrainOptions& o) {
  h.add_option("--samples", o.samples, "folder of `headstart hood-samples`")->required();
  h.add_option("--instances", o.instances, "the instances the samples came from")->required();
  h.add_option("--out", o.out, "model file (.pt; its record beside it as .json)")->required();
  h.add_option("--name", o.name, "name recorded in the model")->capture_default_str();
  h.add_option("--hidden", o.hidden, "hidden width")
      ->check(CLI::Range(4, 512))
      ->capture_default_str();
  h.add_option("--layers", o.layers, "graph attention layers")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  h.add_option("--epochs", o.epochs, "epochs at most")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  h.add_option("--patience", o.patience,
               "stop after this many epochs without a better validation loss (0: never)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  h.add_option("--batch", o.batch, "rounds per gradient step")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  h.add_option("--lr", o.learningRate, "Adam's learning rate")
      ->check(CLI::Range(1e-6, 1.0))
      ->capture_default_str();
  h.add_option("--validation", o.validationFraction, "share of instances held out")
      ->check(CLI::Range(0.0, 0.9))
      ->capture_default_str();
  h.add_option("--seed", o.seed, "seed of split, order and weights")->capture_default_str();
  addRegistered(&h, "threads", o.threads, "torch's here");
}

int runHoods(const HoodTrainOptions& o) {
  std::cout << "epoch  train-loss  val-loss  val-top1  time\n";
  const HoodTrainResult res = trainHoodSelector(o, [](const HoodEpoch& e, bool best) {
    std::cout << fmt::format("{:5}  {:10.4f}  {:8.4f}  {:8.3f}  {:4.0f}s{}\n", e.epoch, e.trainLoss,
                             e.validationLoss, e.validationTop1, e.seconds, best ? "  *" : "");
    std::cout.flush();
  });
  if (interruptRequested()) {
    std::cout << "interrupted: " << o.out << " holds the best epoch so far\n";
    return interruptExitCode();
  }
  const auto best = std::find_if(res.history.begin(), res.history.end(),
                                 [&](const HoodEpoch& e) { return e.epoch == res.bestEpoch; });
  std::cout << fmt::format(
      "hoods: {} training and {} validation rounds, {:.0f} s; best epoch {}: validation top-1 "
      "{:.3f} (uniform choice {:.3f})\nwrote {}\n",
      res.trainRounds, res.validationRounds, res.seconds, res.bestEpoch,
      best == res.history.end() ? 0.0 : best->validationTop1, res.chanceTop1, o.out);
  return 0;
}

}  // namespace

Command addHoodSamples(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "hood-samples",
      "the neighbourhood selector's data: rounds of LNS neighbourhoods on one incumbent per "
      "instance, each evaluated by its sub-MILP or insertion step (--evaluate), with what each "
      "freed and gained (resumable)");
  auto o = std::make_shared<HoodSampleOptions>();
  cmd->add_option("--instances", o->instanceDir, "folder of training instance files")->required();
  cmd->add_option("--out", o->out, "folder: INSTANCE.jsonl per instance (existing ones are kept)")
      ->required();
  cmd->add_option("--rounds", o->rounds, "incumbents per instance at most")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--stall", o->stall,
                  "an instance ends after this many rounds in a row without a better incumbent")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--candidates", o->candidates, "neighbourhoods solved per round")
      ->check(CLI::Range(2, 1000))
      ->capture_default_str();
  cmd->add_option("--evaluate", o->evaluate,
                  "a candidate's gain: milp (its sub-MILP) or insertion (the LNS's insertion step: "
                  "the freed tasks put back cheapest first, about a hundred times cheaper)")
      ->check(CLI::IsMember({"milp", "insertion"}))
      ->capture_default_str();
  cmd->add_option("--advance", o->advance,
                  "plain LNS sub-MILPs between rounds (the incumbent moves on as a search's would)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  cmd->add_option("--min-freed", o->minFreed, "tasks freed at least")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--max-freed", o->maxFreed, "tasks freed at most")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--node-limit", o->nodeLimit, "nodes of each sub-MILP")
      ->check(CLI::Range(1, 100000000))
      ->capture_default_str();
  cmd->add_option("--sub-time-limit", o->subSeconds, "seconds of each sub-MILP")
      ->check(CLI::Range(0.01, 1e5))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "seed of the neighbourhoods and sizes")->capture_default_str();
  return [o] {
    installInterruptHandlers();
    const HoodSampleResult r = collectHoodSamples(*o, [](const std::string& file, int rounds) {
      std::cout << fmt::format("{}: {} rounds\n", file, rounds);
      std::cout.flush();
    });
    std::cout << fmt::format(
        "hood-samples: {} instances ({} rounds, {} sub-MILPs) in {:.0f} s; {} already there, {} "
        "without a feasible start\nwrote {}\n",
        r.instances, r.rounds, r.subMilps, r.seconds, r.skipped, r.failed, o->out);
    return interruptRequested() ? interruptExitCode() : 0;
  };
}

Command addTrain(CLI::App& app) {
  auto* cmd = app.add_subcommand("train", "train the learned policies (bc, then rl)");
  cmd->require_subcommand(1);
  auto bc = std::make_shared<BcOptions>();
  auto* b = cmd->add_subcommand("bc", "behaviour cloning from expert schedules");
  addBcOptions(*b, *bc);
  auto rl = std::make_shared<RlOptions>();
  auto* r = cmd->add_subcommand("rl", "fine-tune a model with policy gradients (REINFORCE)");
  addRlOptions(*r, *rl);
  auto hoods = std::make_shared<HoodTrainOptions>();
  auto* h = cmd->add_subcommand(
      "hoods", "the LNS neighbourhood selector, listwise on the rounds of hood-samples");
  addHoodTrainOptions(*h, *hoods);
  return [bc, rl, hoods, b, h] {
    installInterruptHandlers();
    if (h->parsed()) return runHoods(*hoods);
    return b->parsed() ? runBc(*bc) : runRl(*rl);
  };
}

Command addEvaluate(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "evaluate",
      "compare scheduling policies (no solver): feasibility, quality score, makespan "
      "gap to the best known schedule, time per instance");
  struct Opts {
    std::string instances, best, methods = joinNames(methodNames(MethodKind::Constructive), ","),
                                 out;
    std::vector<std::string> models;
    int repeats = 3;
    RolloutOptions rollouts;
    std::uint64_t seed = 1;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--instances", o->instances, "folder of instance files")->required();
  cmd->add_option("--best", o->best,
                  "folder of best known schedules NAME.json (e.g. an expert folder's solutions/)");
  cmd->add_option("--methods", o->methods,
                  "comma-separated constructive methods: " +
                      joinNames(methodNames(MethodKind::Constructive)))
      ->capture_default_str();
  cmd->add_option("--model", o->models, "NAME=FILE: model of a learned method; repeatable");
  cmd->add_option("--repeats", o->repeats, "timing repetitions per instance (median)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  addOptionSet(cmd, rolloutOptionSet(), o->rollouts, {{"policy-rollouts", "seeded by --seed"}});
  cmd->add_option("--seed", o->seed, "seed of the sampled rollouts (--policy-rollouts)")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "output folder: evaluation.md, evaluation.json")->required();
  return [o] {
    installInterruptHandlers();
    setTorchThreads(1);
    InstanceSource src;
    src.dir = o->instances;
    const std::vector<std::string> paths = resolveInstances(src, o->out);
    EvaluationOptions eo;
    eo.instancePaths = paths;
    eo.bestDir = o->best;
    eo.methods = splitList(o->methods);
    for (const auto& m : eo.methods)
      if (const auto info = findMethod(m); !info || info->kind != MethodKind::Constructive)
        throw InputError("--methods: \"" + m + "\" is not a constructive method (" +
                         joinNames(methodNames(MethodKind::Constructive)) + ")");
    eo.models = parseModelOptions(o->models);
    eo.repeats = o->repeats;
    eo.rollouts = o->rollouts;
    eo.seed = o->seed;
    eo.source = o->instances;
    Progress progress("evaluate", static_cast<long>(paths.size()));
    const Evaluation ev = evaluatePolicies(eo, &progress);
    if (ev.interrupted) return interruptExitCode();
    progress.finish();
    const std::string& md = ev.markdown;
    writeFileAtomic((fs::path(o->out) / "evaluation.md").string(), md);
    writeFileAtomic((fs::path(o->out) / "evaluation.json").string(), ev.document.dump(2) + "\n");
    std::cout << md << "\nwrote " << (fs::path(o->out) / "evaluation.md").string() << "\n";
    return 0;
  };
}

}  // namespace headstart::cli
