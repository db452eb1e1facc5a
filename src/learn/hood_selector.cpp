// The neighbourhood selector (torch): the policies' graph encoder under a head that scores
// each task from its encoding and its place in the incumbent; trained listwise on the rounds
// of `headstart hood-samples`; at run time scored in plain C++ (see hood_selector.hpp).
#include "headstart/learn/hood_selector.hpp"

#include <fmt/format.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>

#include "headstart/core/error.hpp"
#include "headstart/core/files.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/core/provenance.hpp"
#include "headstart/core/random.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/learn/features.hpp"
#include "headstart/learn/gnn_policy.hpp"
#include "headstart/world/instance.hpp"
#include "headstart/world/schedule.hpp"
#include "network.hpp"

namespace headstart {

namespace learn {

struct HoodNetImpl : torch::nn::Module {
  explicit HoodNetImpl(NetConfig c) : config(c) {
    encoder = register_module("encoder", PolicyNet(c));
    head = register_module("head", torch::nn::Linear(c.hidden + kIncumbentFeatures, c.hidden));
    out = register_module("out", torch::nn::Linear(c.hidden, 1));
  }
  /// One logit per task [T] from the tasks' encodings [T, H] and incumbent features [T, F].
  torch::Tensor scoreTasks(const torch::Tensor& taskEncoding, const torch::Tensor& x) {
    return out->forward(torch::relu(head->forward(torch::cat({taskEncoding, x}, 1)))).squeeze(1);
  }
  NetConfig config;
  PolicyNet encoder{nullptr};
  torch::nn::Linear head{nullptr}, out{nullptr};
};
TORCH_MODULE(HoodNet);

namespace {

torch::Tensor featureTensor(const std::vector<float>& x, int rows) {
  return torch::from_blob(const_cast<float*>(x.data()), {rows, kIncumbentFeatures}, torch::kFloat32)
      .clone();
}

// The head in plain C++ for one instance: the encoding's part of the first layer computed
// once per task, the incumbent's part per call.
class PlainScorer {
 public:
  PlainScorer(HoodNet& net, const torch::Tensor& taskEncoding) {
    const torch::NoGradGuard noGrad;
    T_ = static_cast<int>(taskEncoding.size(0));
    H_ = net->config.hidden;
    const torch::Tensor w = net->head->weight.contiguous();  // [H, H + F]
    const torch::Tensor pre =
        (torch::matmul(taskEncoding, w.slice(1, 0, H_).t()) + net->head->bias).contiguous();
    pre_.assign(pre.data_ptr<float>(), pre.data_ptr<float>() + pre.numel());
    const torch::Tensor wx = w.slice(1, H_, H_ + kIncumbentFeatures).contiguous();  // [H, F]
    wx_.assign(wx.data_ptr<float>(), wx.data_ptr<float>() + wx.numel());
    const torch::Tensor w2 = net->out->weight.contiguous();
    w2_.assign(w2.data_ptr<float>(), w2.data_ptr<float>() + w2.numel());
    b2_ = net->out->bias.item<float>();
  }
  std::vector<float> score(const std::vector<float>& x) const {
    std::vector<float> s(T_);
    for (int t = 0; t < T_; ++t) {
      const float* xr = &x[static_cast<std::size_t>(t) * kIncumbentFeatures];
      const float* pr = &pre_[static_cast<std::size_t>(t) * H_];
      float acc = b2_;
      for (int h = 0; h < H_; ++h) {
        float v = pr[h];
        const float* wr = &wx_[static_cast<std::size_t>(h) * kIncumbentFeatures];
        for (int f = 0; f < kIncumbentFeatures; ++f) v += wr[f] * xr[f];
        if (v > 0) acc += w2_[h] * v;
      }
      s[t] = acc;
    }
    return s;
  }
  int tasks() const { return T_; }

 private:
  int T_ = 0, H_ = 0;
  std::vector<float> pre_, wx_, w2_;
  float b2_ = 0.0f;
};

}  // namespace

}  // namespace learn

struct HoodSelector::Impl {
  learn::HoodNet net{nullptr};
  learn::ModelMeta meta;
};

HoodSelector::HoodSelector(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
HoodSelector::~HoodSelector() = default;

std::shared_ptr<const HoodSelector> HoodSelector::load(const std::string& path) {
  auto impl = std::make_unique<Impl>();
  learn::loadModelArchive(path, kHoodModelPredicts, &impl->meta,
                          [&](const learn::NetConfig& config) -> torch::nn::Module& {
                            impl->net = learn::HoodNet(config);
                            return *impl->net;
                          });
  return std::shared_ptr<const HoodSelector>(new HoodSelector(std::move(impl)));
}

std::string HoodSelector::name() const {
  return impl_->meta.name;
}

std::string HoodSelector::trainingJson() const {
  return impl_->meta.trainingJson;
}

std::vector<float> HoodSelector::scores(const Instance& instance, const Schedule& incumbent) const {
  const torch::NoGradGuard noGrad;
  learn::HoodNet& net = impl_->net;
  const learn::Encoded e = net->encoder->encode(learn::toTensors(instanceGraph(instance)));
  const torch::Tensor s =
      net->scoreTasks(e.task, learn::featureTensor(incumbentFeatures(instance, incumbent),
                                                   instance.numTasks()))
          .contiguous();
  return {s.data_ptr<float>(), s.data_ptr<float>() + s.numel()};
}

NeighbourhoodChooser HoodSelector::chooser(const Instance& instance, double temperature) const {
  learn::HoodNet& net = impl_->net;
  torch::Tensor encoding;
  {
    const torch::NoGradGuard noGrad;
    encoding = net->encoder->encode(learn::toTensors(instanceGraph(instance))).task;
  }
  auto scorer = std::make_shared<const learn::PlainScorer>(net, encoding);
  return
      [scorer, temperature](const Instance& inst, const Schedule& incumbent, int count, Rng& rng) {
        if (inst.numTasks() != scorer->tasks())
          throw std::invalid_argument("the neighbourhood selector was made for another instance");
        std::vector<float> keys = scorer->score(incumbentFeatures(inst, incumbent));
        if (temperature > 0)
          for (float& k : keys) {
            // Gumbel top-k: the top-k of score / temperature plus Gumbel noise is a sample of k
            // tasks without replacement from the softmax.
            const double u = std::clamp(rng.uniform(0.0, 1.0), 1e-12, 1.0 - 1e-12);
            k = static_cast<float>(k / temperature - std::log(-std::log(u)));
          }
        return topScoredTasks(keys, count);
      };
}

namespace {

namespace fs = std::filesystem;

struct Round {
  int instance = 0;
  torch::Tensor x;                  // [T, F]
  std::vector<torch::Tensor> sets;  // int64 each
  std::vector<double> gains;
};

// Listwise loss of one round, and whether its best-scored set gained the most.
std::pair<torch::Tensor, bool> roundLoss(learn::HoodNet& net, const learn::GraphTensors& g,
                                         const Round& r) {
  const learn::Encoded e = net->encoder->encode(g);
  const torch::Tensor s = net->scoreTasks(e.task, r.x);
  std::vector<torch::Tensor> means;
  for (const auto& set : r.sets) means.push_back(s.index_select(0, set).mean());
  const torch::Tensor logits = torch::stack(means);
  const double total = std::accumulate(r.gains.begin(), r.gains.end(), 0.0);
  std::vector<float> q;
  for (double v : r.gains) q.push_back(static_cast<float>(v / total));
  const torch::Tensor target = torch::tensor(q);
  const torch::Tensor loss = -(target * torch::log_softmax(logits, 0)).sum();
  const auto top = logits.argmax().item<std::int64_t>();
  const double best = *std::max_element(r.gains.begin(), r.gains.end());
  return {loss, r.gains[static_cast<std::size_t>(top)] >= best - 1e-12};
}

}  // namespace

HoodTrainResult trainHoodSelector(const HoodTrainOptions& o,
                                  const std::function<void(const HoodEpoch&, bool)>& onEpoch) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto since = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  if (!fs::is_directory(o.samples)) throw InputError(o.samples + ": --samples: not a folder");
  if (!fs::is_directory(o.instances)) throw InputError(o.instances + ": --instances: not a folder");
  if (o.out.empty()) throw InputError("train hoods: --out: a model file is needed");
  setTorchThreads(o.threads);
  torch::manual_seed(o.seed);
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(o.samples))
    if (e.path().extension() == ".jsonl") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(o.samples + ": --samples: no sample files (*.jsonl)");
  std::vector<std::unique_ptr<Instance>> instances;
  std::vector<learn::GraphTensors> graphs;
  std::vector<Round> rounds;
  std::map<std::string, int> index;
  for (const auto& file : files) {
    std::ifstream in(file);
    std::string line;
    int lineNo = 0;
    while (std::getline(in, line)) {
      ++lineNo;
      if (line.empty()) continue;
      const auto where = [&](const std::string& what) {
        return InputError(fmt::format("{}: line {}: {}", file.string(), lineNo, what));
      };
      nlohmann::json j;
      try {
        j = nlohmann::json::parse(line);
      } catch (const std::exception& e) {
        throw where(std::string("not JSON (") + e.what() + ")");
      }
      try {
        const std::string name = j.at("instance").get<std::string>();
        auto it = index.find(name);
        if (it == index.end()) {
          const fs::path ip = fs::path(o.instances) / name;
          if (!fs::exists(ip))
            throw where(fmt::format("instance: \"{}\" is not in {}", name, o.instances));
          instances.push_back(std::make_unique<Instance>(readInstance(ip.string())));
          graphs.push_back(learn::toTensors(instanceGraph(*instances.back())));
          it = index.emplace(name, static_cast<int>(graphs.size()) - 1).first;
        }
        const int T = graphs[it->second].numTasks;
        const auto agent = j.at("agent").get<std::vector<int>>();
        const auto start = j.at("start").get<std::vector<double>>();
        const auto finish = j.at("finish").get<std::vector<double>>();
        if (static_cast<int>(agent.size()) != T || start.size() != agent.size() ||
            finish.size() != agent.size())
          throw where(fmt::format("agent/start/finish: {} tasks expected", T));
        Schedule s;
        for (int k = 0; k < T; ++k) s.tasks.push_back({agent[k], start[k], finish[k]});
        const auto sets = j.at("sets").get<std::vector<std::vector<int>>>();
        const auto gains = j.at("gains").get<std::vector<double>>();
        if (sets.size() != gains.size() || sets.size() < 2)
          throw where("sets/gains: as many of each, at least 2");
        Round r;
        r.instance = it->second;
        for (std::size_t c = 0; c < sets.size(); ++c) {
          if (sets[c].empty()) throw where("sets: an empty set");
          for (int k : sets[c])
            if (k < 0 || k >= T) throw where(fmt::format("sets: task {} out of range", k));
          if (!std::isfinite(gains[c]) || gains[c] < 0)
            throw where(fmt::format("gains: {} is not a gain", gains[c]));
          r.sets.push_back(
              torch::tensor(std::vector<std::int64_t>(sets[c].begin(), sets[c].end())));
          r.gains.push_back(gains[c]);
        }
        // A round where nothing gained teaches no ranking.
        if (*std::max_element(r.gains.begin(), r.gains.end()) <= 0) continue;
        r.x = learn::featureTensor(incumbentFeatures(*instances[it->second], s), T);
        rounds.push_back(std::move(r));
      } catch (const InputError&) {
        throw;
      } catch (const std::exception& e) {
        throw where(e.what());
      }
    }
  }
  if (rounds.empty())
    throw InputError(o.samples + ": no round where a neighbourhood gained (nothing to learn)");
  // Held out by instance.
  std::vector<int> order(graphs.size());
  std::iota(order.begin(), order.end(), 0);
  Rng rng(o.seed);
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
  const int held =
      graphs.size() < 2
          ? 0
          : std::max(1, static_cast<int>(std::lround(o.validationFraction *
                                                     static_cast<double>(graphs.size()))));
  std::vector<char> isValidation(graphs.size(), 0);
  for (int i = 0; i < held; ++i) isValidation[order[i]] = 1;
  std::vector<int> train, validation;
  for (int i = 0; i < static_cast<int>(rounds.size()); ++i)
    (isValidation[rounds[i].instance] ? validation : train).push_back(i);
  if (train.empty()) train.swap(validation);

  learn::HoodNet net(learn::NetConfig{o.hidden, o.layers});
  torch::optim::Adam adam(net->parameters(),
                          torch::optim::AdamOptions(o.learningRate).weight_decay(o.weightDecay));
  HoodTrainResult res;
  res.trainRounds = static_cast<int>(train.size());
  res.validationRounds = static_cast<int>(validation.size());
  for (int i : validation.empty() ? train : validation) {
    const auto& g = rounds[i].gains;
    const double best = *std::max_element(g.begin(), g.end());
    res.chanceTop1 += static_cast<double>(std::count_if(
                          g.begin(), g.end(), [&](double v) { return v >= best - 1e-12; })) /
                      static_cast<double>(g.size());
  }
  res.chanceTop1 /= static_cast<double>((validation.empty() ? train : validation).size());
  double bestLoss = kInf;
  int sinceBest = 0;
  for (int epoch = 1; epoch <= o.epochs && !interruptRequested(); ++epoch) {
    for (std::size_t i = train.size(); i > 1; --i) std::swap(train[i - 1], train[rng.below(i)]);
    net->train();
    double sum = 0.0;
    for (std::size_t b = 0; b < train.size(); b += static_cast<std::size_t>(o.batch)) {
      adam.zero_grad();
      std::vector<torch::Tensor> losses;
      for (std::size_t n = b; n < std::min(train.size(), b + o.batch); ++n) {
        const Round& r = rounds[train[n]];
        losses.push_back(roundLoss(net, graphs[r.instance], r).first);
      }
      const torch::Tensor loss = torch::stack(losses).mean();
      loss.backward();
      adam.step();
      sum += loss.item<double>() * static_cast<double>(losses.size());
    }
    HoodEpoch e;
    e.epoch = epoch;
    e.trainLoss = sum / static_cast<double>(train.size());
    {
      net->eval();
      const torch::NoGradGuard noGrad;
      const std::vector<int>& judged = validation.empty() ? train : validation;
      double vl = 0.0, top = 0.0;
      for (int i : judged) {
        const auto [loss, hit] = roundLoss(net, graphs[rounds[i].instance], rounds[i]);
        vl += loss.item<double>();
        top += hit ? 1.0 : 0.0;
      }
      e.validationLoss = vl / static_cast<double>(judged.size());
      e.validationTop1 = top / static_cast<double>(judged.size());
    }
    e.seconds = since();
    const bool best = e.validationLoss < bestLoss - 1e-9;
    res.history.push_back(e);
    if (best) {
      bestLoss = e.validationLoss;
      res.bestEpoch = epoch;
      sinceBest = 0;
      nlohmann::json rec;
      rec["kind"] = "neighbourhood selector";
      rec["samples"] = o.samples;
      rec["train_rounds"] = res.trainRounds;
      rec["validation_rounds"] = res.validationRounds;
      rec["instances"] = graphs.size();
      rec["hidden"] = o.hidden;
      rec["layers"] = o.layers;
      rec["learning_rate"] = o.learningRate;
      rec["batch"] = o.batch;
      rec["seed"] = o.seed;
      rec["best_epoch"] = epoch;
      rec["validation_loss"] = e.validationLoss;
      rec["validation_top1"] = e.validationTop1;
      rec["chance_top1"] = res.chanceTop1;
      rec["instances_dir"] = o.instances;
      rec["validation_fraction"] = o.validationFraction;
      const RunProvenance prov = runProvenance();
      rec["provenance"] = {{"commit", prov.commit}, {"host", prov.host}, {"cpu", prov.cpu}};
      learn::ModelMeta meta;
      meta.name = o.name;
      meta.trainingJson = rec.dump();
      meta.predicts = kHoodModelPredicts;
      learn::saveModelArchive(o.out, *net, net->config, meta);
      writeFileAtomic(fs::path(o.out).replace_extension(".json").string(), rec.dump(2) + "\n");
    } else {
      ++sinceBest;
    }
    if (onEpoch) onEpoch(e, best);
    if (o.patience > 0 && sinceBest >= o.patience) break;
  }
  res.seconds = since();
  return res;
}

}  // namespace headstart
