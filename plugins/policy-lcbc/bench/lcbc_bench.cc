// bench-policy-lcbc: training samples/s of policy-lcbc's network in C++ libtorch against the
// same network, batch and optimiser in Python PyTorch (/usr/bin/python3), side by side in one
// run, both on one thread with OPENBLAS_NUM_THREADS=1.
//
//   bench-policy-lcbc [--steps N] [--batch B (default: 64 and 16)] [--image 64] [--bins K] [--python PATH]
//                     [--allocator tuned|default]
//
// Both sides run with glibc's allocator tuned as the plugin tunes it (TuneAllocatorOnce: the
// heap kept between steps); --allocator default leaves glibc's defaults on both.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "demogen/policy_common/torch_common.h"
#include "lcbc_net.h"

namespace {

using demogen::policy_lcbc::LcbcArchitecture;

struct Options {
  int steps = 60;
  int warmup = 5;
  int batch = 64;
  int bins = 0;
  int image = 64;
  int pairs = 2048;
  int instructions = 22;
  int words = 6;
  int vocab = 40;
  std::string python = "/usr/bin/python3";
  bool tuned_allocator = true;  // as the plugin (policy_common::TuneAllocatorOnce), on both sides
};

// the plugin's network and training step (lcbc_net.h) on synthetic frames, samples/s
double CppSamplesPerSecond(const Options& o) {
  torch::manual_seed(0);
  LcbcArchitecture arch;
  arch.image_size = o.image;
  arch.action_bins = o.bins;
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
  auto encoder = std::make_shared<demogen::policy_lcbc::WordTokenEncoder>(demogen::policy_common::Vocabulary::Build(words),
                                                                           arch.model_dim, arch.max_words);
  auto net = std::make_shared<demogen::policy_lcbc::LcbcNet>(arch, encoder);
  demogen::policy_lcbc::InitParameters(*net, 0);
  net->train();
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(5e-4));

  auto images = torch::randint(0, 256, {o.pairs, 3, o.image, o.image}, torch::kInt64).to(torch::kUInt8);
  auto actions = torch::rand({o.pairs, arch.action_dim}) * 2 - 1;
  auto rows = torch::randint(0, o.instructions, {o.pairs}, torch::kInt64);
  auto order = torch::randperm(o.pairs, torch::kInt64);
  auto step = [&](int i) {
    int64_t start = (static_cast<int64_t>(i) * o.batch) % (o.pairs - o.batch + 1);
    auto idx = order.narrow(0, start, o.batch);
    auto tokens = demogen::policy_lcbc::SelectRows(net->encoder().Encode(instructions), rows.index_select(0, idx));
    auto out = net->forward(images.index_select(0, idx), torch::Tensor(), tokens);
    auto loss = demogen::policy_common::ActionLoss(out, actions.index_select(0, idx), o.bins);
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

// runs the shipped Python script with the same sizes; -1 when it fails
double PythonSamplesPerSecond(const Options& o, std::string* detail) {
  std::string cmd = std::string(o.tuned_allocator ? demogen::policy_common::kTunedAllocatorEnvironment : "") +
                    "OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 " + o.python + " " DEMOGEN_LCBC_BENCH_SCRIPT + " --image " +
                    std::to_string(o.image) + " --vocab " + std::to_string(o.vocab) + " --instructions " +
                    std::to_string(o.instructions) + " --words " + std::to_string(o.words) + " --pairs " +
                    std::to_string(o.pairs) + " --batch " + std::to_string(o.batch) + " --bins " + std::to_string(o.bins) +
                    " --warmup " + std::to_string(o.warmup) + " --steps " + std::to_string(o.steps) + " --threads 1 2>&1";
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
  std::vector<int> batches = {64, 16};  // the plugin's default, and a small one where overhead shows
  for (int i = 1; i + 1 < argc; i += 2) {
    std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--steps") o.steps = std::stoi(value);
    else if (flag == "--batch") batches = {std::stoi(value)};
    else if (flag == "--image") o.image = std::stoi(value);
    else if (flag == "--bins") o.bins = std::stoi(value);
    else if (flag == "--python") o.python = value;
    else if (flag == "--allocator" && (value == "tuned" || value == "default")) o.tuned_allocator = value == "tuned";
    else {
      std::fprintf(stderr, "bench-policy-lcbc: unknown flag %s (--steps --batch --image --bins --python --allocator tuned|default)\n",
                   flag.c_str());
      return 2;
    }
  }
  // OPENBLAS_NUM_THREADS must be in the environment before OpenBLAS starts; it also is set at
  // run time by SetThreadsOnce, so both sides run on one BLAS thread
  setenv("OPENBLAS_NUM_THREADS", "1", 1);
  int threads = demogen::policy_common::SetThreadsOnce(1);
  if (o.tuned_allocator) demogen::policy_common::TuneAllocatorOnce();

  LcbcArchitecture arch;
  arch.image_size = o.image;
  std::printf("policy-lcbc training throughput: %dx%d RGB -> conv 3x3/2 [16, 32, 64] -> %lldx%lld cell tokens + %d word tokens + "
              "action token, transformer encoder %lld layers d=%lld heads=%lld ff=%lld -> %s, Adam, %d steps after %d warm-up, "
              "%d thread(s), OPENBLAS_NUM_THREADS=1, %s allocator; the same network (plugins/policy-lcbc/src/lcbc_net.cc) and step in both\n",
              o.image, o.image, static_cast<long long>(arch.grid()), static_cast<long long>(arch.grid()), o.words,
              static_cast<long long>(arch.layers), static_cast<long long>(arch.model_dim), static_cast<long long>(arch.heads),
              static_cast<long long>(arch.feedforward_dim),
              o.bins ? (std::to_string(4 * o.bins) + " logits, cross-entropy").c_str() : "4 actions, MSE", o.steps, o.warmup,
              threads, o.tuned_allocator ? "glibc's tuned (TuneAllocatorOnce)" : "glibc's default");
  std::printf("  %-6s %22s %22s %14s\n", "batch", "C++ libtorch samples/s", "Python samples/s", "C++ / Python");
  for (int batch : batches) {
    o.batch = batch;
    double cpp = CppSamplesPerSecond(o);
    std::string detail;
    double py = PythonSamplesPerSecond(o, &detail);
    if (py <= 0) {
      std::printf("  %-6d %22.0f %22s\n%s", batch, cpp, "failed:", detail.c_str());
      return 1;
    }
    std::printf("  %-6d %22.0f %22.0f %13.2fx\n", batch, cpp, py, cpp / py);
    std::fflush(stdout);
    if (batch == batches.back()) std::printf("  (C++: libtorch %s; Python: %s)\n", TORCH_VERSION, detail.substr(0, detail.find('\n')).c_str());
  }
  return 0;
}
