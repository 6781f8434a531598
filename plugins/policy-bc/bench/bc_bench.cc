// bench-policy-bc: training samples/s of policy-bc's network in C++ libtorch against the same
// network, batch and optimiser in Python PyTorch (/usr/bin/python3), side by side in one run,
// both on one thread with OPENBLAS_NUM_THREADS=1.
//
//   bench-policy-bc [--steps N] [--batch B (default: 256 and 32)] [--hidden 256,256] [--bins K] [--python PATH]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "bc_net.h"

namespace {

using demogen::policy_bc::Architecture;

struct Options {
  int steps = 300;
  int warmup = 20;
  int batch = 256;
  int bins = 0;
  int pairs = 20000;
  int instructions = 22;
  int words = 5;
  int vocab = 40;
  int embedding_dim = 32;
  std::string hidden = "256,256";
  std::string python = "/usr/bin/python3";
};

std::vector<int64_t> ParseSizes(const std::string& text) {
  std::vector<int64_t> sizes;
  size_t start = 0;
  while (start <= text.size()) {
    size_t comma = text.find(',', start);
    sizes.push_back(std::stoll(text.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return sizes;
}

// the plugin's network and training step (bc_net.h) on synthetic data, samples/s
double CppSamplesPerSecond(const Options& o) {
  torch::manual_seed(0);
  Architecture arch;
  arch.hidden_sizes = ParseSizes(o.hidden);
  arch.embedding_dim = o.embedding_dim;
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
  auto encoder = std::make_shared<demogen::policy_bc::BagOfWordsEncoder>(demogen::policy_bc::Vocabulary::Build(words), o.embedding_dim);
  auto net = std::make_shared<demogen::policy_bc::BcNet>(arch, encoder);
  demogen::policy_bc::InitParameters(*net, 0);
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(1e-3));

  auto states = torch::randn({o.pairs, arch.state_dim});
  auto actions = torch::rand({o.pairs, arch.action_dim}) * 2 - 1;
  auto rows = torch::randint(0, o.instructions, {o.pairs}, torch::kInt64);
  auto order = torch::randperm(o.pairs, torch::kInt64);
  auto step = [&](int i) {
    int64_t start = (static_cast<int64_t>(i) * o.batch) % (o.pairs - o.batch + 1);
    auto idx = order.narrow(0, start, o.batch);
    auto emb = net->encoder().Embed(instructions).index_select(0, rows.index_select(0, idx));
    auto loss = demogen::policy_bc::ActionLoss(net->forward(states.index_select(0, idx), emb), actions.index_select(0, idx), o.bins);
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
  std::string cmd = "OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 " + o.python + " " DEMOGEN_BC_BENCH_SCRIPT +
                    " --hidden " + o.hidden + " --embedding-dim " + std::to_string(o.embedding_dim) + " --vocab " +
                    std::to_string(o.vocab) + " --instructions " + std::to_string(o.instructions) + " --words " +
                    std::to_string(o.words) + " --pairs " + std::to_string(o.pairs) + " --batch " + std::to_string(o.batch) +
                    " --bins " + std::to_string(o.bins) + " --warmup " + std::to_string(o.warmup) + " --steps " +
                    std::to_string(o.steps) + " --threads 1 2>&1";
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
  std::vector<int> batches = {256, 32};  // the plugin's default, and a small one where overhead shows
  for (int i = 1; i + 1 < argc; i += 2) {
    std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--steps") o.steps = std::stoi(value);
    else if (flag == "--batch") batches = {std::stoi(value)};
    else if (flag == "--hidden") o.hidden = value;
    else if (flag == "--bins") o.bins = std::stoi(value);
    else if (flag == "--python") o.python = value;
    else {
      std::fprintf(stderr, "bench-policy-bc: unknown flag %s (--steps --batch --hidden --bins --python)\n", flag.c_str());
      return 2;
    }
  }
  // OPENBLAS_NUM_THREADS must be in the environment before OpenBLAS starts; it also is set at
  // run time by SetThreadsOnce, so both sides run on one BLAS thread
  setenv("OPENBLAS_NUM_THREADS", "1", 1);
  int threads = demogen::policy_bc::SetThreadsOnce(1);

  std::printf("policy-bc training throughput: MLP 39+%d -> [%s] -> %s, Adam, %s, %d steps after %d warm-up, "
              "%d thread(s), OPENBLAS_NUM_THREADS=1; the same network (plugins/policy-bc/src/bc_net.cc) and step in both\n",
              o.embedding_dim, o.hidden.c_str(), o.bins ? (std::to_string(4 * o.bins) + " logits").c_str() : "4",
              o.bins ? "cross-entropy over bins" : "MSE", o.steps, o.warmup, threads);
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
