// policy-bc: the plugin's configuration, a plain struct with a Serialize visitor.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "demogen/config_struct.h"

namespace demogen::policy_bc {

/// Settings of the state-based, language-conditioned behaviour cloning policy. Copyable.
struct PolicyBcConfig {
  std::vector<int64_t> hidden_sizes = {256, 256};
  int embedding_dim = 32;
  double learning_rate = 1e-3;
  double weight_decay = 0.0;
  int batch_size = 256;
  int epochs = 30;
  int max_steps = 0;
  int action_bins = 0;
  int patience = 5;
  int report_every = 50;
  int seed = 0;
  int threads = 1;
  std::string device = "cpu";

  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(DEMOGEN_NVP(hidden_sizes),
             "widths of the MLP's hidden layers, one entry per layer (its length is the number "
             "of hidden layers; ReLU between them)",
             Range{1, 8192});
    a->Visit(DEMOGEN_NVP(embedding_dim),
             "size of the instruction embedding (a learned bag of words over the training "
             "instructions' vocabulary) concatenated with the normalised 39-D state",
             Range{1, 4096});
    a->Visit(DEMOGEN_NVP(learning_rate), "Adam learning rate", Range{1e-7, 1.0});
    a->Visit(DEMOGEN_NVP(weight_decay), "decoupled weight decay (AdamW); 0 = plain Adam", Range{0, 1});
    a->Visit(DEMOGEN_NVP(batch_size), "state-action pairs per optimiser step", Range{1, 1 << 20});
    a->Visit(DEMOGEN_NVP(epochs), "passes over the training pairs", Range{1, 1000000});
    a->Visit(DEMOGEN_NVP(max_steps),
             "most optimiser steps over all epochs; 0 = no limit beyond `epochs`", Range{0, 1e9});
    a->Visit(DEMOGEN_NVP(action_bins),
             "0: continuous actions, the paper's L3 loss (mean squared error); N >= 2: each of the "
             "4 action dimensions is classified into N uniform bins over [-1, 1] with "
             "cross-entropy and decoded to the bin centre (the paper's baselines: 256, the "
             "authors' code: 3)",
             Range{0, 4096});
    a->Visit(DEMOGEN_NVP(patience),
             "early stopping: epochs without a lower validation loss before training ends "
             "(only when a validation set is given; the best validation weights are kept); "
             "0 = never stop early",
             Range{0, 1000000});
    a->Visit(DEMOGEN_NVP(report_every), "optimiser steps between reports of loss and samples/s",
             Range{1, 1000000});
    a->Visit(DEMOGEN_NVP(seed), "seed of weight initialisation and shuffling", Range{0, 2147483647});
    a->Visit(DEMOGEN_NVP(threads),
             "intra-op threads of libtorch, set once per process (the first policy-bc created "
             "decides; interop threads are set to the same). Keep 1 and run with "
             "OPENBLAS_NUM_THREADS=1: on few cores more threads make training slower, and the "
             "plugin is deterministic only with 1",
             Range{1, 256});
    a->Visit(DEMOGEN_NVP(device), "where the network trains and acts (\"cuda\" needs a CUDA build of libtorch and a GPU)",
             Choices{{"cpu", "cuda"}});
  }
};

}  // namespace demogen::policy_bc
