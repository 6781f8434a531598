// policy-rt1: the plugin's configuration, a plain struct with a Serialize visitor.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "demogen/config_struct.h"

namespace demogen::policy_rt1 {

/// Settings of the RT-1-like image policy: a history of camera frames, each through a
/// FiLM-conditioned CNN and TokenLearner-style pooling to a few tokens, a causal transformer
/// over them, and discretised actions. Copyable.
struct PolicyRt1Config {
  // observation
  std::string camera = "agentview";
  int image_size = 64;
  int history = 6;
  // network
  int tokens_per_frame = 8;
  int action_bins = 256;
  std::vector<int64_t> channels = {16, 32, 64};
  int embedding_dim = 32;
  int model_dim = 64;
  int layers = 2;
  int heads = 4;
  // training
  double learning_rate = 3e-4;
  double weight_decay = 0.0;
  int batch_size = 32;
  int epochs = 20;
  int max_steps = 0;
  int patience = 5;
  int report_every = 20;
  int cache_mib = 1024;
  int seed = 0;
  int threads = 1;
  std::string device = "cpu";

  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(DEMOGEN_NVP(camera),
             "Observation::images key Act reads (what `demogen eval --set eval.images=true` passes; "
             "training reads the episodes' video, which is this camera's frames)");
    a->Visit(DEMOGEN_NVP(image_size),
             "side in pixels of the square RGB input; every frame (training and Act) is resized to it, "
             "whatever its size (grey is replicated, alpha dropped)",
             Range{8, 1024});
    a->Visit(DEMOGEN_NVP(history),
             "frames the policy sees: the current one and history - 1 before it (the first frame of an "
             "episode is repeated until there are enough; BeginEpisode clears them)",
             Range{1, 64});
    a->Visit(DEMOGEN_NVP(tokens_per_frame),
             "tokens each frame is reduced to by TokenLearner-style attention pooling of the CNN's map",
             Range{1, 256});
    a->Visit(DEMOGEN_NVP(action_bins),
             "each of the 4 action dimensions is classified into this many uniform bins over [-1, 1] "
             "(cross-entropy; decoded to the likeliest bin's centre). RT-1 and the paper: 256; the "
             "authors' code: 3. At least 2",
             Range{0, 4096});
    a->Visit(DEMOGEN_NVP(channels),
             "output channels of the CNN's 3x3 stride-2 convolutions, one entry per layer, each followed "
             "by FiLM from the instruction embedding and ReLU",
             Range{1, 4096});
    a->Visit(DEMOGEN_NVP(embedding_dim), "size of the instruction embedding (a learned bag of words)",
             Range{1, 4096});
    a->Visit(DEMOGEN_NVP(model_dim), "width of the frame tokens and of the transformer", Range{8, 4096});
    a->Visit(DEMOGEN_NVP(layers), "causal transformer blocks over the history's tokens", Range{1, 64});
    a->Visit(DEMOGEN_NVP(heads), "attention heads (model_dim must be a multiple)", Range{1, 64});
    a->Visit(DEMOGEN_NVP(learning_rate), "Adam learning rate", Range{1e-7, 1.0});
    a->Visit(DEMOGEN_NVP(weight_decay), "decoupled weight decay (AdamW); 0 = plain Adam", Range{0, 1});
    a->Visit(DEMOGEN_NVP(batch_size), "history windows per optimiser step", Range{1, 1 << 20});
    a->Visit(DEMOGEN_NVP(epochs), "passes over the training windows (one per action)", Range{1, 1000000});
    a->Visit(DEMOGEN_NVP(max_steps), "most optimiser steps over all epochs; 0 = no limit beyond `epochs`",
             Range{0, 1e9});
    a->Visit(DEMOGEN_NVP(patience),
             "early stopping: epochs without a lower validation loss before training ends (only with a "
             "validation set; the best validation weights are kept); 0 = never stop early",
             Range{0, 1000000});
    a->Visit(DEMOGEN_NVP(report_every), "optimiser steps between reports of loss and samples/s", Range{1, 1000000});
    a->Visit(DEMOGEN_NVP(cache_mib),
             "most MiB of resized uint8 frames held in memory; training frames that fit are read once, "
             "larger data is streamed every epoch in shuffled chunks of episodes of this size (windows "
             "never cross episodes, so a chunk holds whole windows); validation frames are kept when "
             "the rest of the cache holds them, else streamed at every evaluation",
             Range{1, 1 << 20});
    a->Visit(DEMOGEN_NVP(seed),
             "seed of weight initialisation (a generator of the plugin's own, not torch's process-wide one) "
             "and shuffling",
             Range{0, 2147483647});
    a->Visit(DEMOGEN_NVP(threads),
             "intra-op threads of libtorch, set once per process (the first torch policy created decides). "
             "Keep 1 and run with OPENBLAS_NUM_THREADS=1: on few cores more threads make training slower, "
             "and the plugin is deterministic only with 1",
             Range{1, 256});
    a->Visit(DEMOGEN_NVP(device),
             "where the network trains and acts (\"cuda\" needs a CUDA build of libtorch and a GPU)",
             Choices{{"cpu", "cuda"}});
  }
};

}  // namespace demogen::policy_rt1
