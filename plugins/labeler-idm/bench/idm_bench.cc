// bench-labeler-idm: training samples/s (windows/s) of labeler-idm's network in C++ libtorch
// against the same network, batch, loss and optimiser in Python PyTorch (/usr/bin/python3),
// side by side in one run, both on one thread with OPENBLAS_NUM_THREADS=1.
//
//   bench-labeler-idm [--steps N] [--batch B (default: 32 and 8)] [--bins K] [--image S]
//                     [--encoder flatten|keypoints] [--repeats R] [--python PATH]
//
// Each side runs R times, the two alternating, and the best of each counts: on a machine shared
// with other work the fastest run is the one least disturbed. Both sides get the same glibc
// malloc settings (as policy-common's TuneAllocatorOnce): with glibc's defaults the activations
// of a batch are mmapped and unmapped every step, and a process that ran a larger batch before
// keeps a heap that spares it the page faults, which would favour whichever side runs in one
// process.
#include <dlfcn.h>
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <ATen/Parallel.h>
#include <torch/nn.h>
#include <torch/nn/utils/clip_grad.h>
#include <torch/optim/adamw.h>
#include <torch/version.h>

#include "idm_model.h"

namespace {

using demogen::labeler_idm::IdmArchitecture;

// the configuration of the measured IDM runs
struct Options {
  int steps = 40;
  int warmup = 5;
  int batch = 32;
  int bins = 3;
  int image = 64;
  std::string encoder = "flatten";
  int windows = 512;  // the pool of synthetic windows the batches are drawn from
  int repeats = 3;
  std::string python = "/usr/bin/python3";
};

IdmArchitecture Architecture(const Options& o) {
  IdmArchitecture a;
  a.image_size = o.image;
  a.encoder = o.encoder;
  a.conv_channels = {16, 32, 32};
  a.model_dim = 64;
  a.layers = 1;
  a.heads = 4;
  a.feedforward_dim = 128;
  a.window = 6;
  a.action_bins = o.bins;
  a.action_dims = 4;
  a.state_dims = 39;
  return a;
}
constexpr double kDropout = 0.1;
constexpr double kLearningRate = 1e-3;
constexpr double kWeightDecay = 1e-4;
constexpr double kStateLossWeight = 1.0;

// the plugin's network (idm_model.cc) and training step (IdmLabeler::Loss and Train in
// idm_labeler.cc) on synthetic edge maps, windows/s; `parameters` gets the network's size
double CppSamplesPerSecond(const Options& o, int64_t* parameters) {
  torch::manual_seed(0);
  const IdmArchitecture a = Architecture(o);
  const int64_t w = a.window, b = o.batch;
  demogen::labeler_idm::IdmNet net(a, kDropout);
  net->train();
  *parameters = 0;
  for (const auto& p : net->parameters()) *parameters += p.numel();
  torch::optim::AdamW optimizer(net->parameters(), torch::optim::AdamWOptions(kLearningRate).weight_decay(kWeightDecay));

  // random 0/255 edge maps, bin targets (or values) and states; every frame and transition valid
  auto maps = (torch::randint(0, 2, {o.windows, w, 1, o.image, o.image}, torch::kInt64) * 255).to(torch::kUInt8);
  auto targets = o.bins > 0 ? torch::randint(0, o.bins, {o.windows, w - 1, a.action_dims}, torch::kInt64)
                            : torch::rand({o.windows, w - 1, a.action_dims}) * 2 - 1;
  auto states = torch::randn({o.windows, w, a.state_dims});
  auto padding = torch::zeros({b, w}, torch::kBool);
  auto action_valid = torch::ones({b, w - 1}, torch::kBool);
  auto state_valid = torch::ones({b, w}, torch::kBool);
  auto order = torch::randperm(o.windows, torch::kInt64);
  auto step = [&](int i) {
    int64_t start = (static_cast<int64_t>(i) * b) % (o.windows - b + 1);
    auto idx = order.narrow(0, start, b);
    auto x = maps.index_select(0, idx).view({b * w, 1, o.image, o.image}).to(torch::kFloat).div_(255.0);
    auto out = net->Predict(net->Embed(x).view({b, w, a.model_dim}), padding);
    // actions: every valid (transition, dimension) pair counts once
    auto valid = action_valid.unsqueeze(-1).expand({b, w - 1, a.action_dims}).reshape({-1}).to(torch::kFloat);
    auto count = valid.sum().clamp_min(1);
    auto target = targets.index_select(0, idx).reshape({-1});
    torch::Tensor loss;
    if (o.bins > 0) {
      auto ce = torch::nn::functional::cross_entropy(out.actions.reshape({-1, o.bins}), target,
                                                     torch::nn::functional::CrossEntropyFuncOptions().reduction(torch::kNone));
      loss = (ce * valid).sum() / count;
    } else {
      auto diff = out.actions.reshape({-1}) - target;
      loss = (diff * diff * valid).sum() / count;
    }
    // states, masked MSE
    auto sv = state_valid.unsqueeze(-1).to(torch::kFloat);
    auto diff = out.states - states.index_select(0, idx);
    loss = loss + kStateLossWeight * (diff * diff * sv).sum() / (sv.sum() * a.state_dims).clamp_min(1);
    optimizer.zero_grad();
    loss.backward();
    torch::nn::utils::clip_grad_norm_(net->parameters(), 1.0);
    optimizer.step();
    return loss.item<double>();
  };
  for (int i = 0; i < o.warmup; ++i) step(i);
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < o.steps; ++i) step(i);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return static_cast<double>(o.steps) * o.batch / seconds;
}

// the same malloc settings as TuneMalloc, for the Python process
constexpr const char* kPythonMalloc = "GLIBC_TUNABLES=glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=1073741824";

// runs the shipped Python script with the same sizes; -1 when it fails. `parameters` gets the
// size of its network, which matches the C++ one when the two are built layer for layer alike
double PythonSamplesPerSecond(const Options& o, std::string* detail, int64_t* parameters) {
  std::string cmd = "OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 " + std::string(kPythonMalloc) + " " + o.python +
                    " " DEMOGEN_IDM_BENCH_SCRIPT " --image " + std::to_string(o.image) + " --encoder " + o.encoder + " --windows " + std::to_string(o.windows) +
                    " --batch " + std::to_string(o.batch) + " --bins " + std::to_string(o.bins) + " --warmup " +
                    std::to_string(o.warmup) + " --steps " + std::to_string(o.steps) + " --threads 1 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return -1;
  double value = -1;
  char line[512];
  while (std::fgets(line, sizeof line, pipe) != nullptr) {
    double v = 0;
    long long n = 0;
    if (std::sscanf(line, "samples_per_s %lf", &v) == 1) {
      value = v;
    } else if (std::sscanf(line, "parameters %lld", &n) == 1) {
      *parameters = n;
    } else {
      *detail += line;
    }
  }
  int rc = pclose(pipe);
  return rc == 0 ? value : -1;
}

// allocations up to 32 MiB from the heap, which is kept: no mmap, munmap and page faults per step
void TuneMalloc() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

// one torch thread, one inter-op thread, one OpenBLAS thread: OpenBLAS read its environment
// when it was loaded, before main, so it is also told at run time (as policy-common does)
int SetOneThread() {
  setenv("OPENBLAS_NUM_THREADS", "1", 1);
  for (const char* lib : {"libopenblas.so.0", "libblas.so.3"}) {
    void* handle = dlopen(lib, RTLD_LAZY | RTLD_NOLOAD);
    if (handle == nullptr) continue;
    auto set = reinterpret_cast<void (*)(int)>(dlsym(handle, "openblas_set_num_threads"));
    if (set != nullptr) set(1);
    dlclose(handle);
  }
  at::set_num_threads(1);
  at::set_num_interop_threads(1);
  return at::get_num_threads();
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  std::vector<int> batches = {32, 8};  // the measured runs' batch, and a small one where overhead shows
  for (int i = 1; i + 1 < argc; i += 2) {
    std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--steps") o.steps = std::stoi(value);
    else if (flag == "--batch") batches = {std::stoi(value)};
    else if (flag == "--bins") o.bins = std::stoi(value);
    else if (flag == "--image") o.image = std::stoi(value);
    else if (flag == "--encoder") o.encoder = value;
    else if (flag == "--repeats") o.repeats = std::max(1, std::stoi(value));
    else if (flag == "--python") o.python = value;
    else {
      std::fprintf(stderr, "bench-labeler-idm: unknown flag %s (--steps --batch --bins --image --encoder --repeats --python)\n",
                   flag.c_str());
      return 2;
    }
  }
  if (o.encoder != "flatten" && o.encoder != "keypoints") {
    std::fprintf(stderr, "bench-labeler-idm: --encoder is flatten or keypoints, not %s\n", o.encoder.c_str());
    return 2;
  }
  // before any torch work
  TuneMalloc();
  int threads = SetOneThread();

  const IdmArchitecture a = Architecture(o);
  std::printf("labeler-idm training throughput: windows of %d %dx%d edge maps -> conv 5x5/2, 3x3/2, 3x3/%d [16, 32, 32] -> "
              "%s -> %d, LayerNorm, transformer encoder %d layer(s) d=%d heads=%d ff=%d dropout=%.1f -> %s + %d states, "
              "AdamW lr %g wd %g, clip 1, %d steps after %d warm-up, best of %d, %d thread(s), OPENBLAS_NUM_THREADS=1, malloc mmap threshold 32 MiB and trim threshold 1 GiB; the same network "
              "(plugins/labeler-idm/src/idm_model.cc) and step in both\n",
              a.window, o.image, o.image, o.encoder == "keypoints" ? 1 : 2,
              o.encoder == "keypoints" ? "spatial soft-argmax" : "flatten, linear", a.model_dim, a.layers, a.model_dim,
              a.heads, a.feedforward_dim, kDropout,
              o.bins ? (std::to_string(a.action_dims * o.bins) + " logits per transition, cross-entropy").c_str()
                     : "4 actions per transition, MSE",
              a.state_dims, kLearningRate, kWeightDecay, o.steps, o.warmup, o.repeats, threads);
  std::printf("  %-6s %22s %22s %14s\n", "batch", "C++ libtorch windows/s", "Python windows/s", "C++ / Python");
  for (int batch : batches) {
    o.batch = batch;
    int64_t cpp_parameters = 0, py_parameters = -1;
    double cpp = 0, py = 0;
    std::string detail;
    for (int r = 0; r < o.repeats && py >= 0; ++r) {
      cpp = std::max(cpp, CppSamplesPerSecond(o, &cpp_parameters));
      detail.clear();
      const double v = PythonSamplesPerSecond(o, &detail, &py_parameters);
      py = v < 0 ? -1 : std::max(py, v);
    }
    if (py <= 0) {
      std::printf("  %-6d %22.0f %22s\n%s", batch, cpp, "failed:", detail.c_str());
      return 1;
    }
    std::printf("  %-6d %22.0f %22.0f %13.2fx\n", batch, cpp, py, cpp / py);
    std::fflush(stdout);
    if (py_parameters != cpp_parameters) {
      std::printf("  the two networks differ: %lld parameters in C++, %lld in Python\n", static_cast<long long>(cpp_parameters),
                  static_cast<long long>(py_parameters));
      return 1;
    }
    if (batch == batches.back()) {
      std::printf("  (%lld parameters in both; C++: libtorch %s; Python: %s)\n", static_cast<long long>(cpp_parameters),
                  TORCH_VERSION, detail.substr(0, detail.find('\n')).c_str());
    }
  }
  return 0;
}
