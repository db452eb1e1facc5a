// The policy network (internal, torch): a heterogeneous graph attention encoder in the
// spirit of HetGAT (one attention per edge type, messages written on index_select and
// index_add, vectorised over edges) and a scorer for (agent, task) dispatch candidates.
#pragma once

#include <torch/torch.h>

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "headstart/core/random.hpp"
#include "headstart/learn/features.hpp"

namespace headstart::learn {

struct NetConfig {
  int hidden = 32;
  int layers = 2;
};

/// One edge type as tensors.
struct EdgeTensors {
  torch::Tensor src, dst, features;  // int64 [E], int64 [E], float [E, dim]
};

enum Relation { AgentToTask, TaskToAgent, OrderForward, OrderBackward, NearTravel, kRelations };

struct GraphTensors {
  int numAgents = 0, numTasks = 0;
  torch::Tensor agentX, taskX;
  std::array<EdgeTensors, kRelations> edges;
};

GraphTensors toTensors(const InstanceGraph& g);

/// Attention of one edge type: messages from source nodes (with the edge features), weighted
/// by a softmax over each destination's incoming edges.
struct RelationAttentionImpl : torch::nn::Module {
  RelationAttentionImpl(int srcDim, int dstDim, int edgeDim, int hidden);
  /// Aggregated messages per destination node [numDst, hidden].
  torch::Tensor forward(const torch::Tensor& hSrc, const torch::Tensor& hDst, const EdgeTensors& e);
  torch::nn::Linear message{nullptr}, query{nullptr};
  int hidden;
};
TORCH_MODULE(RelationAttention);

struct HetGatLayerImpl : torch::nn::Module {
  HetGatLayerImpl(int agentDim, int taskDim, int hidden);
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& hA, const torch::Tensor& hT,
                                                  const GraphTensors& g);
  torch::nn::Linear selfAgent{nullptr}, selfTask{nullptr};
  std::array<RelationAttention, kRelations> relations{nullptr, nullptr, nullptr, nullptr, nullptr};
  torch::nn::LayerNorm normAgent{nullptr}, normTask{nullptr};
};
TORCH_MODULE(HetGatLayer);

/// Per-instance encodings, projected for the scorer.
struct Encoded {
  torch::Tensor agent, task;  // [A, hidden], [T, hidden]
};

struct PolicyNetImpl : torch::nn::Module {
  explicit PolicyNetImpl(NetConfig config);
  Encoded encode(const GraphTensors& g);
  /// One logit per candidate: candAgent, candTask int64 [N], features float [N, F].
  torch::Tensor score(const Encoded& enc, const torch::Tensor& candAgent,
                      const torch::Tensor& candTask, const torch::Tensor& features);
  NetConfig config;
  torch::nn::Linear inAgent{nullptr}, inTask{nullptr};
  torch::nn::ModuleList layers;
  torch::nn::Linear outAgent{nullptr}, outTask{nullptr}, candidate{nullptr}, hidden2{nullptr},
      logit{nullptr};
};
TORCH_MODULE(PolicyNet);

/// PolicyNetImpl::score for inference, in plain C++: the scorer's weights and one instance's
/// encodings copied out of torch once, each candidate then scored in cache with no tensor
/// made. At these sizes torch's cost per call and per intermediate tensor, not arithmetic,
/// dominates a rollout; the logits agree with score()'s to float rounding (a test checks).
class CandidateScorer {
 public:
  /// `vectorExtensions`: use the AVX2/FMA code where the CPU has it (false: the baseline
  /// x86-64 code everywhere, for tests).
  CandidateScorer(PolicyNet& net, const Encoded& enc, bool vectorExtensions = true);
  /// The logits of n candidates: agent[c], task[c], features row c (kCandidateFeatures).
  void score(const std::int32_t* agent, const std::int32_t* task, const float* features, int n,
             float* out) const;

 private:
  int hidden_;
  bool vectorExtensions_;
  std::vector<float> agent_, task_;         // [A, H], [T, H] (the candidate bias in agent_)
  std::vector<float> candidateT_;           // [F, H]: the candidate layer, transposed
  std::vector<float> hidden2T_, hidden2B_;  // [H, H] transposed, [H]
  std::vector<float> logitW_;               // [H]
  float logitB_ = 0.0f;
};

/// A dispatch episode with its decisions, as tensors for one batched forward pass.
struct Episode {
  GraphTensors graph;
  torch::Tensor candAgent, candTask, features;  // all steps' candidates, concatenated
  torch::Tensor padded;                         // int64 [steps, maxCandidates] into candidates
                                                // (index N = padding)
  torch::Tensor target;                         // int64 [steps]: column of the decision
  torch::Tensor choices;                        // float [steps]: 1 where more than one choice
  int steps = 0;
};

/// Replays `decisions` (each must be a candidate of its step) and records every step.
Episode buildEpisode(const Instance& instance, const std::vector<std::pair<int, int>>& decisions);

/// Log-probabilities of the episode's decisions [steps] and whether each was the argmax.
struct EpisodeLogProbs {
  torch::Tensor logProb;  // [steps]
  torch::Tensor correct;  // bool [steps]
};
EpisodeLogProbs episodeLogProbs(PolicyNet& net, const Episode& ep);

/// Rolls the policy out through the timing engine: greedy (argmax) when `rng` is null, else
/// sampled from the softmax at `temperature`. Returns the decisions.
/// `samples` sampled rollouts (sample s seeded seed + s) with the graph encoded once;
/// `greedyFirst`: the greedy rollout before them. `stop` (if set) is asked before each sample,
/// with the seconds the last rollout took; true ends the list there. `jobs` > 1: the samples
/// shared out over that many worker processes, the same ones in the same order. `giveUp`
/// (GnnPolicy::bestRollout's) is asked inside the rollouts made in this process.
std::vector<std::vector<std::pair<int, int>>> rollouts(
    PolicyNet& net, const Instance& instance, int samples, std::uint64_t seed, double temperature,
    bool greedyFirst = false, const std::function<bool(double)>& stop = {}, int jobs = 1,
    const std::function<bool(double)>& giveUp = {});
std::vector<std::pair<int, int>> rollout(PolicyNet& net, const Instance& instance, Rng* rng,
                                         double temperature = 1.0);

/// The greedy rollout's softmax (temperature 1) over each task's candidates at the step it
/// was dispatched, agents x tasks, row-major; a task never dispatched has none.
std::vector<double> softmaxAssignments(PolicyNet& net, const Instance& instance);

/// The schedule the timing engine builds from dispatch decisions.
Schedule replaySchedule(const Instance& instance,
                        const std::vector<std::pair<int, int>>& decisions);

/// Model files: a torch archive with the network and its metadata.
inline constexpr const char* kModelFormat = "headstart-gnn-policy";
/// Version 2 added `predicts`; version 1 files are read as predicting kModelPredicts (the
/// only kind they could be).
inline constexpr int kModelFormatVersion = 2;
/// What the network outputs, recorded in the file: one score per able (agent, task) pair at
/// each dispatch step, from which come a schedule (greedy or sampled rollouts) and, through
/// the softmax over a task's able agents and over rollouts, assignment probabilities.
inline constexpr const char* kModelPredicts = "assignment-scores";
struct ModelMeta {
  std::string name;          ///< bc, bcrl, or what the user called it
  std::string trainingJson;  ///< how it was trained (JSON text)
  std::string predicts = kModelPredicts;
  int formatVersion = kModelFormatVersion;  ///< of the file read (loadModel)
};
void saveModel(const std::string& path, PolicyNet& net, const ModelMeta& meta);
/// Throws InputError naming the file when it is not a headstart model or does not fit.
PolicyNet loadModel(const std::string& path, ModelMeta* meta = nullptr);
/// The same archive for any network of this layout (the neighbourhood selector's too):
/// meta.predicts is what it records. The loader checks the file as loadModel does, refuses
/// one that predicts anything but `predicts`, builds the network by `make(config)` and
/// checks its weights' shapes and values.
void saveModelArchive(const std::string& path, torch::nn::Module& net, const NetConfig& config,
                      const ModelMeta& meta);
void loadModelArchive(const std::string& path, const std::string& predicts, ModelMeta* meta,
                      const std::function<torch::nn::Module&(const NetConfig&)>& make);

}  // namespace headstart::learn
