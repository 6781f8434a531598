// bench-policy-rt1: training samples/s of policy-rt1's network in C++ libtorch against the same
// network, batch and optimiser in Python PyTorch (/usr/bin/python3), side by side in one run,
// both on one thread with OPENBLAS_NUM_THREADS=1.
//
//   bench-policy-rt1 [--steps N] [--batch B (default: 32 and 8)] [--image 64] [--history 6] [--tokens 8]
//                    [--bins 256] [--channels 16,32,64] [--model-dim 64] [--layers 2] [--heads 4] [--python PATH]
//                    [--allocator tuned|default]
//
// Both sides run with glibc's allocator tuned as the plugin tunes it (TuneAllocatorOnce: the
// heap kept between steps); --allocator default leaves glibc's defaults on both.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "demogen/policy_common/torch_common.h"
#include "rt1_net.h"

namespace {

using demogen::policy_rt1::Rt1Architecture;

struct Options {
  int steps = 30;
  int warmup = 3;
  int batch = 32;
  int frames = 512;        // resized uint8 frames held, as the plugin's cache
  int episode_length = 32;  // windows repeat an episode's first frame before its start
  int instructions = 11;
  int words = 5;
  int vocab = 40;
  Rt1Architecture arch;
  std::string python = "/usr/bin/python3";
  bool tuned_allocator = true;  // as the plugin (policy_common::TuneAllocatorOnce), on both sides
};


// the plugin's network (rt1_net.cc) and training step (rt1_policy.cc: windows gathered from the
// cached frames, every instruction embedded, ActionLoss, Adam) on synthetic data, samples/s
double CppSamplesPerSecond(const Options& o) {
  torch::manual_seed(0);
  const Rt1Architecture& a = o.arch;
  // a vocabulary of o.vocab words and instructions of o.words random words each
  std::vector<std::string> words;
  for (int i = 1; i < o.vocab; ++i) words.push_back("w" + std::to_string(i));
  std::vector<std::string> instructions;
  auto word_ids = torch::randint(0, o.vocab - 1, {o.instructions * o.words}, torch::kInt64);
  for (int i = 0; i < o.instructions; ++i) {
    std::string s;
    for (int k = 0; k < o.words; ++k) s += words[static_cast<size_t>(word_ids[i * o.words + k].item<int64_t>())] + " ";
    instructions.push_back(s);
  }
  auto encoder = std::make_shared<demogen::policy_rt1::BagOfWordsEncoder>(demogen::policy_common::Vocabulary::Build(words),
                                                                           a.embedding_dim);
  auto net = std::make_shared<demogen::policy_rt1::Rt1Net>(a, encoder);
  demogen::policy_rt1::InitParameters(*net, 0);
  net->train();
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(3e-4));

  // cached frames, each window's rows of them (oldest first), actions, instruction rows
  auto frames = torch::randint(0, 256, {o.frames, 3, a.image_size, a.image_size}, torch::kInt64).to(torch::kUInt8);
  std::vector<int64_t> rows_of_windows;
  for (int64_t w = 0; w < o.frames; ++w) {
    const int64_t first = w / o.episode_length * o.episode_length;
    for (int64_t k = a.history - 1; k >= 0; --k) rows_of_windows.push_back(std::max(first, w - k));
  }
  auto history = torch::tensor(rows_of_windows, torch::kInt64).reshape({o.frames, a.history});
  auto actions = torch::rand({o.frames, a.action_dim}) * 2 - 1;
  auto rows = torch::randint(0, o.instructions, {o.frames}, torch::kInt64);
  auto order = torch::randperm(o.frames, torch::kInt64);
  auto step = [&](int i) {
    int64_t start = (static_cast<int64_t>(i) * o.batch) % (o.frames - o.batch + 1);
    auto idx = order.narrow(0, start, o.batch);
    auto x = frames.index_select(0, history.index_select(0, idx).reshape({-1}))
                 .reshape({o.batch, a.history, 3, a.image_size, a.image_size});
    auto emb = net->encoder().Embed(instructions).index_select(0, rows.index_select(0, idx));
    auto loss = demogen::policy_common::ActionLoss(net->forward(x, emb), actions.index_select(0, idx), a.action_bins);
    optimizer.zero_grad();
    loss.backward();
    optimizer.step();
    return loss.item<double>();
  };
  for (int i = 0; i < o.warmup; ++i) step(i);
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < o.steps; ++i) step(i);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return static_cast<double>(o.steps) * o.batch / seconds;
}

std::vector<int64_t> Split(const std::string& list) {
  std::vector<int64_t> v;
  for (size_t at = 0; at < list.size();) {
    size_t comma = list.find(',', at);
    v.push_back(std::stoll(list.substr(at, comma - at)));
    at = comma == std::string::npos ? list.size() : comma + 1;
  }
  return v;
}

std::string Join(const std::vector<int64_t>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + std::to_string(v[i]);
  return s;
}

// runs the shipped Python script with the same sizes; -1 when it fails
double PythonSamplesPerSecond(const Options& o, std::string* detail) {
  const Rt1Architecture& a = o.arch;
  std::string cmd = std::string(o.tuned_allocator ? demogen::policy_common::kTunedAllocatorEnvironment : "") + "OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 " + o.python + " " DEMOGEN_RT1_BENCH_SCRIPT + " --image " +
                    std::to_string(a.image_size) + " --history " + std::to_string(a.history) + " --tokens " +
                    std::to_string(a.tokens_per_frame) + " --bins " + std::to_string(a.action_bins) + " --channels " +
                    Join(a.channels) + " --embedding-dim " + std::to_string(a.embedding_dim) + " --model-dim " +
                    std::to_string(a.model_dim) + " --layers " + std::to_string(a.layers) + " --heads " + std::to_string(a.heads) +
                    " --vocab " + std::to_string(o.vocab) + " --instructions " + std::to_string(o.instructions) + " --words " +
                    std::to_string(o.words) + " --frames " + std::to_string(o.frames) + " --episode-length " +
                    std::to_string(o.episode_length) + " --batch " + std::to_string(o.batch) + " --warmup " +
                    std::to_string(o.warmup) + " --steps " + std::to_string(o.steps) + " --threads 1 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return -1;
  double value = -1;
  char line[512];
  while (std::fgets(line, sizeof line, pipe) != nullptr) {
    double v = 0;
    if (std::sscanf(line, "samples_per_s %lf", &v) == 1) {
      value = v;
    } else {
      *detail += line;
    }
  }
  int rc = pclose(pipe);
  return rc == 0 ? value : -1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  std::vector<int> batches = {32, 8};  // the plugin's default, and a small one where overhead shows
  for (int i = 1; i + 1 < argc; i += 2) {
    std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--steps") o.steps = std::stoi(value);
    else if (flag == "--batch") batches = {std::stoi(value)};
    else if (flag == "--image") o.arch.image_size = std::stoi(value);
    else if (flag == "--history") o.arch.history = std::stoi(value);
    else if (flag == "--tokens") o.arch.tokens_per_frame = std::stoi(value);
    else if (flag == "--bins") o.arch.action_bins = std::stoi(value);
    else if (flag == "--channels") o.arch.channels = Split(value);
    else if (flag == "--model-dim") o.arch.model_dim = std::stoi(value);
    else if (flag == "--layers") o.arch.layers = std::stoi(value);
    else if (flag == "--heads") o.arch.heads = std::stoi(value);
    else if (flag == "--python") o.python = value;
    else if (flag == "--allocator" && (value == "tuned" || value == "default")) o.tuned_allocator = value == "tuned";
    else {
      std::fprintf(stderr, "bench-policy-rt1: unknown flag %s (--steps --batch --image --history --tokens --bins --channels --model-dim --layers --heads --python --allocator tuned|default)\n",
                   flag.c_str());
      return 2;
    }
  }
  // OPENBLAS_NUM_THREADS must be in the environment before OpenBLAS starts; it also is set at
  // run time by SetThreadsOnce, so both sides run on one BLAS thread
  setenv("OPENBLAS_NUM_THREADS", "1", 1);
  int threads = demogen::policy_common::SetThreadsOnce(1);
  if (o.tuned_allocator) demogen::policy_common::TuneAllocatorOnce();
  const Rt1Architecture& a = o.arch;
  std::printf("policy-rt1 training throughput: windows of %d frames of %dx%d RGB, FiLM CNN [%s] -> %d tokens/frame -> %d causal "
              "blocks d=%d heads=%d -> 4x%d bin logits, cross-entropy, Adam, %d steps after %d warm-up, %d thread(s), "
              "OPENBLAS_NUM_THREADS=1, %s allocator; the same network (plugins/policy-rt1/src/rt1_net.cc) and step in both\n",
              static_cast<int>(a.history), static_cast<int>(a.image_size), static_cast<int>(a.image_size), Join(a.channels).c_str(),
              static_cast<int>(a.tokens_per_frame), static_cast<int>(a.layers), static_cast<int>(a.model_dim),
              static_cast<int>(a.heads), static_cast<int>(a.action_bins), o.steps, o.warmup, threads,
              o.tuned_allocator ? "glibc's tuned (TuneAllocatorOnce)" : "glibc's default");
  std::printf("  %-6s %22s %22s %14s\n", "batch", "C++ libtorch samples/s", "Python samples/s", "C++ / Python");
  for (int batch : batches) {
    o.batch = batch;
    double cpp = CppSamplesPerSecond(o);
    std::string detail;
    double py = PythonSamplesPerSecond(o, &detail);
    if (py <= 0) {
      std::printf("  %-6d %22.1f %22s\n%s", batch, cpp, "failed:", detail.c_str());
      return 1;
    }
    std::printf("  %-6d %22.1f %22.1f %13.2fx\n", batch, cpp, py, cpp / py);
    std::fflush(stdout);
    if (batch == batches.back()) std::printf("  (C++: libtorch %s; Python: %s)\n", TORCH_VERSION, detail.substr(0, detail.find('\n')).c_str());
  }
  return 0;
}
