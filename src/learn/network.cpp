#include "network.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <torch/version.h>
#include <unistd.h>

#include <chrono>

#include <boost/crc.hpp>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <type_traits>
#include <vector>

#include "headstart/core/bytes.hpp"
#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/core/option_registry.hpp"
#include "headstart/core/workers.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/schedule/timing.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/world/instance.hpp"

namespace headstart::learn {

namespace {

torch::Tensor floatTensor(const std::vector<float>& v, std::int64_t rows, std::int64_t cols) {
  if (rows == 0) return torch::zeros({0, cols});
  return torch::from_blob(const_cast<float*>(v.data()), {rows, cols}, torch::kFloat32).clone();
}

torch::Tensor longTensor(const std::vector<std::int64_t>& v) {
  if (v.empty()) return torch::zeros({0}, torch::kInt64);
  return torch::from_blob(const_cast<std::int64_t*>(v.data()),
                          {static_cast<std::int64_t>(v.size())}, torch::kInt64)
      .clone();
}

torch::Tensor longTensor(const std::vector<std::int32_t>& v) {
  std::vector<std::int64_t> w(v.begin(), v.end());
  return longTensor(w);
}

EdgeTensors toTensors(const EdgeSet& e, int dim) {
  return {longTensor(e.src), longTensor(e.dst), floatTensor(e.features, e.size(), dim)};
}

int edgeDim(int relation) {
  return relation <= TaskToAgent ? kAgentTaskEdgeFeatures : kTaskTaskEdgeFeatures;
}

}  // namespace

GraphTensors toTensors(const InstanceGraph& g) {
  GraphTensors t;
  t.numAgents = g.numAgents;
  t.numTasks = g.numTasks;
  t.agentX = floatTensor(g.agentFeatures, g.numAgents, kAgentFeatures);
  t.taskX = floatTensor(g.taskFeatures, g.numTasks, kTaskFeatures);
  t.edges[AgentToTask] = toTensors(g.agentToTask, kAgentTaskEdgeFeatures);
  t.edges[TaskToAgent] = toTensors(g.taskToAgent, kAgentTaskEdgeFeatures);
  t.edges[OrderForward] = toTensors(g.orderForward, kTaskTaskEdgeFeatures);
  t.edges[OrderBackward] = toTensors(g.orderBackward, kTaskTaskEdgeFeatures);
  t.edges[NearTravel] = toTensors(g.nearTravel, kTaskTaskEdgeFeatures);
  return t;
}

RelationAttentionImpl::RelationAttentionImpl(int srcDim, int dstDim, int edgeDim, int hidden_)
    : hidden(hidden_) {
  message = register_module("message", torch::nn::Linear(srcDim + edgeDim, hidden));
  query = register_module("query", torch::nn::Linear(dstDim, hidden));
}

torch::Tensor RelationAttentionImpl::forward(const torch::Tensor& hSrc, const torch::Tensor& hDst,
                                             const EdgeTensors& e) {
  const std::int64_t numDst = hDst.size(0);
  torch::Tensor out = torch::zeros({numDst, hidden}, hDst.options());
  if (e.src.numel() == 0) return out;
  const torch::Tensor m =
      message->forward(torch::cat({hSrc.index_select(0, e.src), e.features}, 1));  // [E, H]
  const torch::Tensor q = query->forward(hDst).index_select(0, e.dst);             // [E, H]
  const torch::Tensor logits =
      torch::leaky_relu((q * m).sum(1) / std::sqrt(static_cast<double>(hidden)), 0.2);
  // Softmax over each destination's incoming edges. Logits are bounded, so subtracting the
  // relation's overall maximum (a constant for the gradient) keeps every exp in range.
  const torch::Tensor bounded = torch::clamp(logits, -20.0, 20.0);
  const torch::Tensor ex = torch::exp(bounded - bounded.max().detach());
  const torch::Tensor denom = torch::zeros({numDst}, ex.options()).index_add(0, e.dst, ex);
  const torch::Tensor alpha = ex / (denom.index_select(0, e.dst) + 1e-12);
  return out.index_add(0, e.dst, m * alpha.unsqueeze(1));
}

HetGatLayerImpl::HetGatLayerImpl(int agentDim, int taskDim, int hidden) {
  selfAgent = register_module("self_agent", torch::nn::Linear(agentDim, hidden));
  selfTask = register_module("self_task", torch::nn::Linear(taskDim, hidden));
  const char* names[kRelations] = {"agent_task", "task_agent", "order_fwd", "order_bwd", "near"};
  for (int r = 0; r < kRelations; ++r) {
    const int src = r == AgentToTask ? agentDim : taskDim;
    const int dst = r == TaskToAgent ? agentDim : taskDim;
    relations[r] = register_module(names[r], RelationAttention(src, dst, edgeDim(r), hidden));
  }
  normAgent =
      register_module("norm_agent", torch::nn::LayerNorm(torch::nn::LayerNormOptions({hidden})));
  normTask =
      register_module("norm_task", torch::nn::LayerNorm(torch::nn::LayerNormOptions({hidden})));
}

std::pair<torch::Tensor, torch::Tensor> HetGatLayerImpl::forward(const torch::Tensor& hA,
                                                                 const torch::Tensor& hT,
                                                                 const GraphTensors& g) {
  torch::Tensor a =
      selfAgent->forward(hA) + relations[TaskToAgent]->forward(hT, hA, g.edges[TaskToAgent]);
  torch::Tensor t = selfTask->forward(hT) +
                    relations[AgentToTask]->forward(hA, hT, g.edges[AgentToTask]) +
                    relations[OrderForward]->forward(hT, hT, g.edges[OrderForward]) +
                    relations[OrderBackward]->forward(hT, hT, g.edges[OrderBackward]) +
                    relations[NearTravel]->forward(hT, hT, g.edges[NearTravel]);
  return {torch::relu(normAgent->forward(a)), torch::relu(normTask->forward(t))};
}

PolicyNetImpl::PolicyNetImpl(NetConfig c) : config(c) {
  const int H = config.hidden;
  inAgent = register_module("in_agent", torch::nn::Linear(kAgentFeatures, H));
  inTask = register_module("in_task", torch::nn::Linear(kTaskFeatures, H));
  layers = register_module("layers", torch::nn::ModuleList());
  for (int l = 0; l < config.layers; ++l) layers->push_back(HetGatLayer(H, H, H));
  outAgent = register_module("out_agent", torch::nn::Linear(H, H));
  outTask = register_module("out_task", torch::nn::Linear(H, H));
  candidate = register_module("candidate", torch::nn::Linear(kCandidateFeatures, H));
  hidden2 = register_module("hidden2", torch::nn::Linear(H, H));
  logit = register_module("logit", torch::nn::Linear(H, 1));
}

Encoded PolicyNetImpl::encode(const GraphTensors& g) {
  torch::Tensor a = torch::relu(inAgent->forward(g.agentX));
  torch::Tensor t = torch::relu(inTask->forward(g.taskX));
  for (const auto& m : *layers) {
    auto [a2, t2] = m->as<HetGatLayerImpl>()->forward(a, t, g);
    a = a + a2;  // residual
    t = t + t2;
  }
  return {outAgent->forward(a), outTask->forward(t)};
}

torch::Tensor PolicyNetImpl::score(const Encoded& enc, const torch::Tensor& candAgent,
                                   const torch::Tensor& candTask, const torch::Tensor& features) {
  torch::Tensor z = torch::relu(enc.agent.index_select(0, candAgent) +
                                enc.task.index_select(0, candTask) + candidate->forward(features));
  z = torch::relu(hidden2->forward(z));
  return logit->forward(z).squeeze(1);
}

Episode buildEpisode(const Instance& instance, const std::vector<std::pair<int, int>>& decisions) {
  Episode ep;
  ep.graph = toTensors(instanceGraph(instance));
  TimingEngine engine(instance, OrderHandling::Respect);
  DecisionStep step;
  std::vector<std::int32_t> agents, tasks;
  std::vector<float> features;
  std::vector<std::vector<std::int64_t>> rows;
  std::vector<std::int64_t> target;
  std::vector<float> choices;
  std::int64_t offset = 0;
  for (const auto& [agent, task] : decisions) {
    decisionStep(instance, engine, step);
    int chosen = -1;
    for (int c = 0; c < step.size(); ++c)
      if (step.agent[c] == agent && step.task[c] == task) chosen = c;
    if (chosen < 0)
      throw std::invalid_argument(fmt::format("decision (agent {}, task {}) is not a candidate",
                                              instance.agent(agent).id, instance.task(task).id));
    std::vector<std::int64_t> row(static_cast<std::size_t>(step.size()));
    for (int c = 0; c < step.size(); ++c) row[static_cast<std::size_t>(c)] = offset + c;
    offset += step.size();
    rows.push_back(std::move(row));
    target.push_back(chosen);
    choices.push_back(step.size() > 1 ? 1.0f : 0.0f);
    agents.insert(agents.end(), step.agent.begin(), step.agent.end());
    tasks.insert(tasks.end(), step.task.begin(), step.task.end());
    features.insert(features.end(), step.features.begin(), step.features.end());
    engine.append(agent, task);
  }
  ep.steps = static_cast<int>(rows.size());
  std::size_t width = 1;
  for (const auto& r : rows) width = std::max(width, r.size());
  std::vector<std::int64_t> padded(rows.size() * width, offset);  // offset = the padding slot
  for (std::size_t s = 0; s < rows.size(); ++s)
    std::copy(rows[s].begin(), rows[s].end(),
              padded.begin() + static_cast<std::ptrdiff_t>(s * width));
  ep.candAgent = longTensor(agents);
  ep.candTask = longTensor(tasks);
  ep.features = floatTensor(features, offset, kCandidateFeatures);
  ep.padded = longTensor(padded).view({ep.steps, static_cast<std::int64_t>(width)});
  ep.target = longTensor(target);
  ep.choices = torch::from_blob(choices.data(), {ep.steps}, torch::kFloat32).clone();
  return ep;
}

EpisodeLogProbs episodeLogProbs(PolicyNet& net, const Episode& ep) {
  const Encoded enc = net->encode(ep.graph);
  const torch::Tensor s = net->score(enc, ep.candAgent, ep.candTask, ep.features);
  const torch::Tensor withPad = torch::cat({s, torch::full({1}, -1e9, s.options())});
  const torch::Tensor logits =
      withPad.index_select(0, ep.padded.reshape({-1})).view({ep.steps, ep.padded.size(1)});
  const torch::Tensor lp = torch::log_softmax(logits, 1);
  EpisodeLogProbs out;
  out.logProb = lp.gather(1, ep.target.unsqueeze(1)).squeeze(1);
  out.correct = logits.argmax(1).eq(ep.target);
  return out;
}

namespace {
std::vector<std::pair<int, int>> rolloutScored(const CandidateScorer& scorer,
                                               const Instance& instance, Rng* rng,
                                               double temperature,
                                               std::vector<double>* shares = nullptr,
                                               const std::function<bool(double)>* stop = nullptr);
}  // namespace

std::vector<double> softmaxAssignments(PolicyNet& net, const Instance& instance) {
  torch::NoGradGuard noGrad;
  const CandidateScorer scorer(net, net->encode(toTensors(instanceGraph(instance))));
  std::vector<double> shares(static_cast<std::size_t>(instance.numAgents()) *
                                 static_cast<std::size_t>(instance.numTasks()),
                             0.0);
  rolloutScored(scorer, instance, nullptr, 1.0, &shares);
  return shares;
}

std::vector<std::pair<int, int>> rollout(PolicyNet& net, const Instance& instance, Rng* rng,
                                         double temperature) {
  torch::NoGradGuard noGrad;
  const GraphTensors g = toTensors(instanceGraph(instance));
  const CandidateScorer scorer(net, net->encode(g));
  return rolloutScored(scorer, instance, rng, temperature);
}

std::vector<std::vector<std::pair<int, int>>> rollouts(PolicyNet& net, const Instance& instance,
                                                       int samples, std::uint64_t seed,
                                                       double temperature, bool greedyFirst,
                                                       const std::function<bool(double)>& stop,
                                                       int jobs,
                                                       const std::function<bool(double)>& giveUp) {
  using Clock = std::chrono::steady_clock;
  torch::NoGradGuard noGrad;
  auto t0 = Clock::now();
  const GraphTensors g = toTensors(instanceGraph(instance));
  const CandidateScorer scorer(net, net->encode(g));  // once for every sample
  std::vector<std::vector<std::pair<int, int>>> out;
  // The greedy rollout, given up (RolloutAbandoned) where it would end past the budget.
  if (greedyFirst)
    out.push_back(rolloutScored(scorer, instance, nullptr, temperature, nullptr, &giveUp));
  double last = std::chrono::duration<double>(Clock::now() - t0).count();
  if (jobs > 1 && samples > 1) {
    // The samples shared out over worker processes, the same ones in order. The graph is
    // encoded here, before the fork: the workers only score (plain arithmetic, no torch).
    // `last` is each worker's own after the fork.
    const std::vector<std::string> made =
        mapInWorkerProcesses(samples, jobs, [&](int s) -> std::string {
          if (stop && stop(last)) return {};
          const auto begin = Clock::now();
          Rng rng(seed + static_cast<std::uint64_t>(s));
          std::vector<int> flat;
          for (const auto& [agent, task] : rolloutScored(scorer, instance, &rng, temperature))
            flat.insert(flat.end(), {agent, task});
          last = std::chrono::duration<double>(Clock::now() - begin).count();
          ByteWriter w;
          w.put(flat);
          return w.bytes;
        });
    for (const std::string& bytes : made) {
      if (bytes.empty()) continue;  // the budget ended it
      std::vector<int> flat;
      ByteReader r(bytes);
      r.get(flat);
      std::vector<std::pair<int, int>> decisions;
      for (std::size_t n = 0; n + 1 < flat.size(); n += 2)
        decisions.emplace_back(flat[n], flat[n + 1]);
      out.push_back(std::move(decisions));
    }
    return out;
  }
  for (int s = 0; s < samples; ++s) {
    if (stop && stop(last)) break;
    t0 = Clock::now();
    Rng rng(seed + static_cast<std::uint64_t>(s));
    try {
      out.push_back(rolloutScored(scorer, instance, &rng, temperature, nullptr, &giveUp));
    } catch (const RolloutAbandoned&) {
      if (out.empty()) throw;
      break;  // a sampled one past the budget: the best of those made
    }
    last = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  return out;
}

namespace {

std::vector<float> floats(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().to(torch::kFloat32).contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

}  // namespace

CandidateScorer::CandidateScorer(PolicyNet& net, const Encoded& enc, bool vectorExtensions)
    : hidden_(static_cast<int>(enc.agent.size(1))), vectorExtensions_(vectorExtensions) {
  torch::NoGradGuard noGrad;
  const torch::Tensor bias = net->candidate->bias.detach();
  agent_ = floats(enc.agent + bias.unsqueeze(0));
  task_ = floats(enc.task);
  candidateT_ = floats(net->candidate->weight.t());
  hidden2T_ = floats(net->hidden2->weight.t());
  hidden2B_ = floats(net->hidden2->bias);
  logitW_ = floats(net->logit->weight.reshape({-1}));
  logitB_ = floats(net->logit->bias).at(0);
}

namespace {

// The scorer's arithmetic for a hidden width known at compile time (the shipped models' 32
// and the other widths training offers are instantiated), so that the hidden vector stays
// in registers; H = 0 is the general loop for any other width.
template <int HFixed>
inline __attribute__((always_inline)) void scoreCandidates(
    int hidden, const float* agentEnc, const float* taskEnc, const float* candidateT,
    const float* hidden2T, const float* hidden2B, const float* logitW, float logitB,
    const std::int32_t* agent, const std::int32_t* task, const float* features, int n, float* out) {
  const std::size_t H =
      HFixed > 0 ? static_cast<std::size_t>(HFixed) : static_cast<std::size_t>(hidden);
  constexpr std::size_t kStack = HFixed > 0 ? static_cast<std::size_t>(HFixed) : 1;
  float zs[kStack], hs[kStack];
  std::vector<float> zv, hv;
  if (HFixed == 0) {
    zv.resize(H);
    hv.resize(H);
  }
  float* z = HFixed > 0 ? zs : zv.data();
  float* h = HFixed > 0 ? hs : hv.data();
  for (int c = 0; c < n; ++c) {
    // z = relu(agent + task + candidate(features)); h = relu(hidden2(z)); the loops run over
    // contiguous rows of the transposed weights, so the compiler vectorises them.
    const float* ea = agentEnc + static_cast<std::size_t>(agent[c]) * H;
    const float* et = taskEnc + static_cast<std::size_t>(task[c]) * H;
    for (std::size_t j = 0; j < H; ++j) z[j] = ea[j] + et[j];
    const float* x = features + static_cast<std::size_t>(c) * kCandidateFeatures;
    for (int f = 0; f < kCandidateFeatures; ++f) {
      const float xf = x[f];
      const float* w = candidateT + static_cast<std::size_t>(f) * H;
      for (std::size_t j = 0; j < H; ++j) z[j] += w[j] * xf;
    }
    for (std::size_t i = 0; i < H; ++i) h[i] = hidden2B[i];
    for (std::size_t j = 0; j < H; ++j) {
      const float zj = std::max(z[j], 0.0f);
      const float* w = hidden2T + j * H;
      for (std::size_t i = 0; i < H; ++i) h[i] += w[i] * zj;
    }
    float logit = logitB;
    for (std::size_t i = 0; i < H; ++i) logit += logitW[i] * std::max(h[i], 0.0f);
    out[c] = logit;
  }
}

}  // namespace

// Each width is compiled twice, for AVX2 with FMA and for the baseline x86-64; the first is
// used where the CPU has both (checked once).
#if defined(__x86_64__) && defined(__GNUC__)
#define HEADSTART_SCORER_FAST 1
#define HEADSTART_TARGET_AVX2 __attribute__((target("avx2,fma")))
#else
#define HEADSTART_SCORER_FAST 0
#define HEADSTART_TARGET_AVX2
#endif

using ScoreFn = void (*)(int, const float*, const float*, const float*, const float*, const float*,
                         const float*, float, const std::int32_t*, const std::int32_t*,
                         const float*, int, float*);

#define HEADSTART_SCORER(NAME, TARGET, WIDTH)                                                  \
  TARGET void NAME(int hidden, const float* a, const float* t, const float* c, const float* w, \
                   const float* b, const float* l, float lb, const std::int32_t* agent,        \
                   const std::int32_t* task, const float* features, int n, float* out) {       \
    scoreCandidates<WIDTH>(hidden, a, t, c, w, b, l, lb, agent, task, features, n, out);       \
  }
namespace {
HEADSTART_SCORER(score16, , 16)
HEADSTART_SCORER(score32, , 32)
HEADSTART_SCORER(score64, , 64)
HEADSTART_SCORER(scoreAny, , 0)
#if HEADSTART_SCORER_FAST
HEADSTART_SCORER(score16Avx2, HEADSTART_TARGET_AVX2, 16)
HEADSTART_SCORER(score32Avx2, HEADSTART_TARGET_AVX2, 32)
HEADSTART_SCORER(score64Avx2, HEADSTART_TARGET_AVX2, 64)
HEADSTART_SCORER(scoreAnyAvx2, HEADSTART_TARGET_AVX2, 0)
#endif

ScoreFn scorerFor(int hidden, bool vectorExtensions) {
#if HEADSTART_SCORER_FAST
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  if (avx2 && vectorExtensions)
    return hidden == 16   ? score16Avx2
           : hidden == 32 ? score32Avx2
           : hidden == 64 ? score64Avx2
                          : scoreAnyAvx2;
#else
  (void)vectorExtensions;
#endif
  return hidden == 16 ? score16 : hidden == 32 ? score32 : hidden == 64 ? score64 : scoreAny;
}
}  // namespace
#undef HEADSTART_SCORER

void CandidateScorer::score(const std::int32_t* agent, const std::int32_t* task,
                            const float* features, int n, float* out) const {
  scorerFor(hidden_, vectorExtensions_)(hidden_, agent_.data(), task_.data(), candidateT_.data(),
                                        hidden2T_.data(), hidden2B_.data(), logitW_.data(), logitB_,
                                        agent, task, features, n, out);
}

namespace {

// One rollout through the timing engine: the argmax at each step with a null generator,
// else inverse-CDF sampling from the softmax at `temperature` with headstart's own
// generator (so runs repeat everywhere), in double precision. `shares` (agents x tasks),
// when given, receives for each task dispatched the softmax (temperature 1, as trained)
// over its candidates at that step: the network's probability of each agent for it.
std::vector<std::pair<int, int>> rolloutScored(const CandidateScorer& scorer,
                                               const Instance& instance, Rng* rng,
                                               double temperature, std::vector<double>* shares,
                                               const std::function<bool(double)>* stop) {
  using Clock = std::chrono::steady_clock;
  const auto began = Clock::now();
  TimingEngine engine(instance, OrderHandling::Respect);
  DecisionStep step;
  std::vector<std::pair<int, int>> decisions;
  decisions.reserve(static_cast<std::size_t>(instance.numTasks()));
  std::vector<float> s;
  std::vector<double> weight;
  while (engine.numScheduled() < instance.numTasks()) {
    // Every 16 decisions: the rest of this rollout at the pace so far (an overestimate: a step
    // costs its candidates, fewer as tasks are dispatched) asked of the budget.
    const int done = engine.numScheduled();
    if (stop && *stop && done > 0 && done % 16 == 0) {
      const double spent = std::chrono::duration<double>(Clock::now() - began).count();
      const double rest = spent / done * (instance.numTasks() - done);
      if ((*stop)(rest))
        throw RolloutAbandoned(fmt::format(
            "the learned rollout would end past its share of the budget: {:.1f} s for {} of "
            "{} decisions, about {:.0f} s more at that pace",
            spent, done, instance.numTasks(), rest));
    }
    decisionStep(instance, engine, step);
    // No reachable candidate: the rest stays unscheduled (the validator names the tasks).
    if (step.size() == 0) break;
    const int n = step.size();
    int chosen = 0;
    if (n > 1) {
      s.resize(static_cast<std::size_t>(n));
      scorer.score(step.agent.data(), step.task.data(), step.features.data(), n, s.data());
      if (!rng) {
        for (int c = 1; c < n; ++c)
          if (s[c] > s[chosen]) chosen = c;  // the first of the highest
      } else {
        const double top = *std::max_element(s.begin(), s.end());
        weight.resize(static_cast<std::size_t>(n));
        double total = 0.0;
        for (int c = 0; c < n; ++c)
          total += weight[static_cast<std::size_t>(c)] =
              std::exp((static_cast<double>(s[c]) - top) / temperature);
        const double u = rng->uniform() * total;
        double acc = 0.0;
        chosen = n - 1;
        for (int c = 0; c < n; ++c) {
          acc += weight[static_cast<std::size_t>(c)];
          if (u < acc) {
            chosen = c;
            break;
          }
        }
      }
    }
    if (shares) {
      const int task = step.task[chosen];
      const auto at = [&](int c) {
        return static_cast<std::size_t>(step.agent[c]) *
                   static_cast<std::size_t>(instance.numTasks()) +
               static_cast<std::size_t>(task);
      };
      if (n == 1) {
        (*shares)[at(0)] = 1.0;
      } else {
        double top = -std::numeric_limits<double>::infinity(), total = 0.0;
        for (int c = 0; c < n; ++c)
          if (step.task[c] == task) top = std::max(top, static_cast<double>(s[c]));
        for (int c = 0; c < n; ++c)
          if (step.task[c] == task) total += std::exp(static_cast<double>(s[c]) - top);
        for (int c = 0; c < n; ++c)
          if (step.task[c] == task)
            (*shares)[at(c)] = std::exp(static_cast<double>(s[c]) - top) / total;
      }
    }
    decisions.emplace_back(step.agent[chosen], step.task[chosen]);
    engine.append(step.agent[chosen], step.task[chosen]);
  }
  return decisions;
}

}  // namespace

Schedule replaySchedule(const Instance& instance,
                        const std::vector<std::pair<int, int>>& decisions) {
  TimingEngine engine(instance, OrderHandling::Respect);
  for (const auto& [agent, task] : decisions) engine.append(agent, task);
  return engine.schedule();
}

void saveModel(const std::string& path, PolicyNet& net, const ModelMeta& meta) {
  ModelMeta m = meta;
  m.predicts = kModelPredicts;
  saveModelArchive(path, *net, net->config, m);
}

void saveModelArchive(const std::string& path, torch::nn::Module& net, const NetConfig& config,
                      const ModelMeta& meta) {
  torch::serialize::OutputArchive archive;
  archive.write("headstart_format", c10::IValue(std::string(kModelFormat)));
  archive.write("format_version", c10::IValue(static_cast<std::int64_t>(kModelFormatVersion)));
  archive.write("feature_layout", c10::IValue(static_cast<std::int64_t>(kFeatureLayoutVersion)));
  archive.write("predicts", c10::IValue(meta.predicts));
  archive.write("hidden", c10::IValue(static_cast<std::int64_t>(config.hidden)));
  archive.write("layers", c10::IValue(static_cast<std::int64_t>(config.layers)));
  archive.write("name", c10::IValue(meta.name));
  archive.write("training", c10::IValue(meta.trainingJson));
  torch::serialize::OutputArchive weights;
  net.save(weights);
  archive.write("net", weights);
  std::ostringstream out;
  archive.save_to(out);
  writeFileAtomic(path, out.str());
}

namespace {

void loadChecked(const std::string& path, const std::string& predicts, ModelMeta* meta,
                 const std::function<torch::nn::Module&(const NetConfig&)>& make);

// A damaged archive makes torch's readers throw whatever their layer throws (c10::Error,
// TorchScript's parser errors, std::out_of_range from its tables): all of them are bad
// input here, told in one printable line.
std::string firstLine(const char* what) {
  std::string out;
  for (const char* c = what; *c && *c != '\n' && out.size() < 160; ++c)
    out += (*c >= 32 && *c < 127) ? *c : '?';
  return out;
}

// torch 1.13's archive reader is not safe on hostile files: some damaged archives crash it
// (SIGSEGV in its TorchScript type parser, found by Network.DamagedModelFilesAreRefusedOrWork).
// So a model file is first read by a forked child; only a file the child read to the end
// without crashing is read here. A child that threw is not a crash: the read here throws the
// same InputError. The child computes nothing (one torch thread, no BLAS), so forking a
// process that already runs torch is safe.
void probeInChild(const std::string& path, const std::function<void()>& read) {
  int fds[2];
  if (::pipe(fds) != 0) return;  // cannot probe: read directly, as before
  std::fflush(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return;
  }
  if (pid == 0) {
    ::close(fds[0]);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) _exit(1);
    try {
      torch::set_num_threads(1);
      read();
    } catch (...) {
    }
    writeAll(fds[1], "ok");
    _exit(0);
  }
  ::close(fds[1]);
  std::string said;
  char buf[16];
  for (ssize_t got; (got = ::read(fds[0], buf, sizeof buf)) != 0;) {
    if (got < 0) {
      if (errno == EINTR) continue;
      break;
    }
    said.append(buf, static_cast<std::size_t>(got));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (said != "ok" || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw InputError(
        path + ": not a headstart model (damaged: torch's reader crashed on it" +
        (WIFSIGNALED(status) ? std::string(", ") + ::strsignal(WTERMSIG(status)) : std::string()) +
        ")");
}

// A torch archive is a zip file whose entries are stored uncompressed, each with its CRC-32 in
// the central directory. Checking every entry's CRC (and that the directory's offsets stay in
// the file) before torch reads anything refuses damaged files deterministically: the forked
// probe alone is not enough, since some damaged archives crash torch's reader only sometimes
// (it reads garbage whose effect depends on the memory layout), so a probe that survived does
// not prove the read here will. Entries the check cannot follow (compressed, zip64) are left
// to the probe.
void verifyArchiveChecksums(const std::string& path) {
  const std::string b = readFile(path);
  auto damaged = [&](const std::string& why) {
    return InputError(path + ": not a headstart model (damaged: " + why + ")");
  };
  auto u16 = [&](std::size_t at) -> std::uint32_t {
    return static_cast<std::uint8_t>(b[at]) | static_cast<std::uint8_t>(b[at + 1]) << 8;
  };
  auto u32 = [&](std::size_t at) -> std::uint32_t { return u16(at) | u16(at + 2) << 16; };
  if (b.size() < 22) throw damaged("too short for a zip archive");
  // The end-of-central-directory record: the last signature within its comment's reach.
  std::size_t eocd = std::string::npos;
  for (std::size_t at = b.size() - 22;; --at) {
    if (u32(at) == 0x06054b50u) {
      eocd = at;
      break;
    }
    if (at == 0 || b.size() - at > 22 + 0xFFFF) break;
  }
  if (eocd == std::string::npos) throw damaged("no zip directory");
  const std::uint32_t entries = u16(eocd + 10), dirSize = u32(eocd + 12), dirAt = u32(eocd + 16);
  if (entries == 0xFFFF || dirSize == 0xFFFFFFFFu || dirAt == 0xFFFFFFFFu) return;  // zip64
  if (static_cast<std::uint64_t>(dirAt) + dirSize > eocd)
    throw damaged("zip directory out of place");
  std::size_t at = dirAt;
  for (std::uint32_t n = 0; n < entries; ++n) {
    if (at + 46 > eocd || u32(at) != 0x02014b50u) throw damaged("zip directory entry");
    const std::uint32_t method = u16(at + 10), crc = u32(at + 16), size = u32(at + 20);
    const std::uint32_t nameLen = u16(at + 28), extraLen = u16(at + 30), commentLen = u16(at + 32);
    const std::uint32_t local = u32(at + 42);
    if (size == 0xFFFFFFFFu || local == 0xFFFFFFFFu) return;  // zip64 entry
    if (static_cast<std::uint64_t>(local) + 30 > dirAt || u32(local) != 0x04034b50u)
      throw damaged("zip entry header");
    const std::uint64_t data =
        static_cast<std::uint64_t>(local) + 30 + u16(local + 26) + u16(local + 28);
    if (data + size > dirAt) throw damaged("zip entry out of place");
    if (method == 0) {
      boost::crc_32_type sum;
      sum.process_bytes(b.data() + data, size);
      if (sum.checksum() != crc)
        throw damaged(fmt::format("checksum of entry {} of {}", n + 1, entries));
    }
    at += 46 + static_cast<std::size_t>(nameLen) + extraLen + commentLen;
  }
  if (at != static_cast<std::size_t>(dirAt) + dirSize) throw damaged("zip directory size");
}

}  // namespace

PolicyNet loadModel(const std::string& path, ModelMeta* meta) {
  PolicyNet net{nullptr};
  loadModelArchive(path, kModelPredicts, meta, [&](const NetConfig& config) -> torch::nn::Module& {
    net = PolicyNet(config);
    return *net;
  });
  return net;
}

void loadModelArchive(const std::string& path, const std::string& predicts, ModelMeta* meta,
                      const std::function<torch::nn::Module&(const NetConfig&)>& make) {
  try {
    if (!std::filesystem::exists(path)) throw InputError(path + ": model file not found");
    verifyArchiveChecksums(path);
    // The child reads the file as the kind asked for, weights included (a file of another
    // kind is refused at its header, here as there).
    probeInChild(path, [&] { loadChecked(path, predicts, nullptr, make); });
    loadChecked(path, predicts, meta, make);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path + ": not a headstart model (damaged: " + firstLine(e.what()) + ")");
  }
}

namespace {

void loadChecked(const std::string& path, const std::string& expected, ModelMeta* meta,
                 const std::function<torch::nn::Module&(const NetConfig&)>& make) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": model file not found");
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const c10::Error&) {
    throw InputError(path + ": not a headstart model (not a torch archive)");
  }
  auto readInt = [&](const char* key) -> std::int64_t {
    c10::IValue v;
    if (!archive.try_read(key, v) || !v.isInt())
      throw InputError(fmt::format("{}: not a headstart model ({} missing)", path, key));
    return v.toInt();
  };
  auto readString = [&](const char* key) -> std::string {
    c10::IValue v;
    if (!archive.try_read(key, v) || !v.isString())
      throw InputError(fmt::format("{}: not a headstart model ({} missing)", path, key));
    return v.toStringRef();
  };
  if (readString("headstart_format") != kModelFormat)
    throw InputError(path + ": headstart_format: not \"" + std::string(kModelFormat) + "\"");
  const auto version = readInt("format_version");
  if (version < 1 || version > kModelFormatVersion)
    throw InputError(fmt::format("{}: format_version: {} (this build reads 1 to {})", path, version,
                                 kModelFormatVersion));
  if (const auto v = readInt("feature_layout"); v != kFeatureLayoutVersion)
    throw InputError(
        fmt::format("{}: feature_layout: {} (this build computes layout {}: retrain the model)",
                    path, v, kFeatureLayoutVersion));
  // What the model predicts: recorded from version 2 on; a network of another kind, even
  // with weights of the right shapes, would be read as something it is not.
  const std::string predicts = version >= 2 ? readString("predicts") : kModelPredicts;
  if (predicts != expected)
    throw InputError(fmt::format(
        "{}: predicts: \"{}\" ({} use models that predict \"{}\")", path, predicts,
        expected == kModelPredicts ? "this build's policies" : "neighbourhood selectors",
        expected));
  NetConfig config;
  config.hidden = static_cast<int>(readInt("hidden"));
  config.layers = static_cast<int>(readInt("layers"));
  // The same bounds as training's --hidden and --layers, checked before anything is built, so
  // that a damaged header cannot make the loader allocate gigabytes.
  requireInRange("hidden", config.hidden, path);
  requireInRange("layers", config.layers, path);
  torch::nn::Module& net = make(config);
  // torch's Module::load replaces each tensor with the stored one whatever its shape: record
  // the shapes the architecture needs and compare after loading.
  std::map<std::string, std::vector<std::int64_t>> shapes;
  for (const auto& p : net.named_parameters()) shapes[p.key()] = p.value().sizes().vec();
  for (const auto& b : net.named_buffers()) shapes[b.key()] = b.value().sizes().vec();
  try {
    torch::serialize::InputArchive weights;
    archive.read("net", weights);
    net.load(weights);
  } catch (const c10::Error& e) {
    throw InputError(path + ": net: weights do not fit the network (" +
                     std::string(e.what_without_backtrace()).substr(0, 200) + ")");
  }
  auto checkTensor = [&](const std::string& name, const torch::Tensor& t) {
    const auto it = shapes.find(name);
    if (it == shapes.end() || t.sizes().vec() != it->second)
      throw InputError(fmt::format("{}: net.{}: shape {} does not fit the network (needs {})", path,
                                   name, fmt::join(t.sizes().vec(), "x"),
                                   it == shapes.end()
                                       ? std::string("nothing")
                                       : fmt::format("{}", fmt::join(it->second, "x"))));
    if (!torch::isfinite(t).all().item<bool>())
      throw InputError(fmt::format(
          "{}: net.{}: holds NaN or infinite weights (a damaged model file)", path, name));
  };
  for (const auto& p : net.named_parameters()) checkTensor(p.key(), p.value());
  for (const auto& b : net.named_buffers()) checkTensor(b.key(), b.value());
  net.eval();
  if (meta) {
    meta->name = readString("name");
    meta->trainingJson = readString("training");
    meta->predicts = predicts;
    meta->formatVersion = static_cast<int>(version);
  }
}

}  // namespace

}  // namespace headstart::learn

namespace headstart {

struct GnnPolicy::Impl {
  learn::PolicyNet net{nullptr};
  learn::ModelMeta meta;
};

GnnPolicy::GnnPolicy(std::unique_ptr<Impl> impl, std::string path)
    : impl_(std::move(impl)), path_(std::move(path)) {}
GnnPolicy::~GnnPolicy() = default;

std::unique_ptr<GnnPolicy> GnnPolicy::load(const std::string& path) {
  auto impl = std::make_unique<Impl>();
  impl->net = learn::loadModel(path, &impl->meta);
  return std::unique_ptr<GnnPolicy>(new GnnPolicy(std::move(impl), path));
}

std::string GnnPolicy::name() const {
  return impl_->meta.name;
}

std::string GnnPolicy::trainingJson() const {
  return impl_->meta.trainingJson;
}

Schedule GnnPolicy::schedule(const Instance& instance) const {
  return learn::replaySchedule(instance, learn::rollout(impl_->net, instance, nullptr));
}

AssignmentPrediction GnnPolicy::predictAssignments(const Instance& instance, int samples,
                                                   std::uint64_t seed, double temperature) const {
  if (samples < 1) throw InputError("predictions: samples must be at least 1");
  const int A = instance.numAgents(), T = instance.numTasks();
  AssignmentPrediction p;
  p.numAgents = A;
  p.numTasks = T;
  p.samples = samples;
  p.probability.assign(static_cast<std::size_t>(A) * T, 0.0);
  for (const auto& decisions : learn::rollouts(impl_->net, instance, samples, seed, temperature))
    for (const auto& [agent, task] : decisions) p.probability[agent * T + task] += 1.0 / samples;
  return p;
}

AssignmentPrediction GnnPolicy::predictSoftmax(const Instance& instance) const {
  AssignmentPrediction p;
  p.numAgents = instance.numAgents();
  p.numTasks = instance.numTasks();
  p.samples = 0;
  p.probability = learn::softmaxAssignments(impl_->net, instance);
  return p;
}

BestRollout GnnPolicy::bestRollout(const Instance& instance, int rollouts, std::uint64_t seed,
                                   double temperature, const std::function<bool(double)>& stop,
                                   int jobs, const std::function<bool(double)>& giveUp) const {
  if (rollouts < 1) throw InputError("policy rollouts must be at least 1");
  if (!(temperature > 0.0) || !std::isfinite(temperature))
    throw InputError(fmt::format("policy temperature {} is not a positive number", temperature));
  std::vector<Schedule> schedules;
  for (const auto& decisions : learn::rollouts(impl_->net, instance, rollouts - 1, seed,
                                               temperature, true, stop, jobs, giveUp))
    schedules.push_back(learn::replaySchedule(instance, decisions));
  return bestOf(instance, std::move(schedules));
}

Schedule GnnPolicy::sample(const Instance& instance, std::uint64_t seed, double temperature) const {
  Rng rng(seed);
  return learn::replaySchedule(instance, learn::rollout(impl_->net, instance, &rng, temperature));
}

std::string torchVersion() {
  return fmt::format("libtorch {}.{}.{}", TORCH_VERSION_MAJOR, TORCH_VERSION_MINOR,
                     TORCH_VERSION_PATCH);
}

void setTorchThreads(int threads) {
  at::set_num_threads(std::max(1, threads));
}

}  // namespace headstart
