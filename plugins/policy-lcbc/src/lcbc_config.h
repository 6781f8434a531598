// policy-lcbc: the plugin's configuration, a plain struct with a Serialize visitor.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "demogen/config_struct.h"

namespace demogen::policy_lcbc {

/// Settings of the LCBC-like image policy: a CNN over the camera frame and learned word
/// embeddings of the instruction, fused as tokens by a transformer encoder. Copyable.
struct PolicyLcbcConfig {
  // observation
  std::string camera = "agentview";
  int image_size = 64;
  int augment_shift = 0;
  bool use_state = false;
  int state_dims = 0;
  // network
  std::vector<int64_t> conv_channels = {16, 32, 64};
  int model_dim = 64;
  int layers = 2;
  int heads = 4;
  int feedforward_dim = 128;
  int max_words = 16;
  bool film = false;
  int keypoints = 0;
  double dropout = 0.0;
  int action_bins = 0;
  int chunk_size = 1;
  double ensemble_decay = 0.01;
  int pause_steps = 0;
  double pause_cm = 1.0;
  double pause_openness = 0.1;
  // training
  double learning_rate = 5e-4;
  double weight_decay = 0.0;
  int batch_size = 64;
  int epochs = 20;
  int max_steps = 0;
  int patience = 3;
  int report_every = 50;
  int cache_mib = 1024;
  int seed = 0;
  int threads = 1;
  std::string device = "cpu";

  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(DEMOGEN_NVP(camera),
             "Observation::images key of the frame Act reads (eval renders it with eval.images = true; "
             "training reads the episodes' video, which train.camera selects)");
    a->Visit(DEMOGEN_NVP(image_size),
             "side in pixels of the square RGB input; every frame (training and Act) is resized to it, "
             "whatever its size", Range{8, 1024});
    a->Visit(DEMOGEN_NVP(augment_shift),
             "training only: each frame, once resized to image_size, is moved by a random whole number of "
             "pixels in [-augment_shift, augment_shift] along each axis (edges repeated; the random-shift "
             "augmentation of image RL and robomimic), drawn anew every time a batch uses it; Act and the "
             "validation loss read frames unmoved; 0 = off; less than image_size / 2",
             Range{0, 512});
    a->Visit(DEMOGEN_NVP(use_state),
             "also give the normalised 39-D state as one more token (LCBC is an image policy: false)");
    a->Visit(DEMOGEN_NVP(state_dims),
             "with use_state: how many leading dimensions of the state the token reads; 0 = all of them "
             "(every episode's state must then have the same size), 4 = the hand's position and the "
             "gripper's openness (obs[0:4]), the proprioception a robot reads and what labeler-pose labels "
             "in generated demos (episodes with longer states, the experts' 39-D, give their first 4)",
             Range{0, 4096});
    a->Visit(DEMOGEN_NVP(conv_channels),
             "channels of the image encoder's 3x3 stride-2 convolutions, one per layer; the last feature "
             "map's cells (image_size / 2^layers per side) are the image tokens",
             Range{1, 4096});
    a->Visit(DEMOGEN_NVP(model_dim), "width of every token of the transformer encoder", Range{8, 4096});
    a->Visit(DEMOGEN_NVP(layers), "transformer encoder layers", Range{1, 64});
    a->Visit(DEMOGEN_NVP(heads), "attention heads (must divide model_dim)", Range{1, 64});
    a->Visit(DEMOGEN_NVP(feedforward_dim), "hidden width of each encoder layer's feed-forward block", Range{1, 65536});
    a->Visit(DEMOGEN_NVP(max_words), "instruction tokens kept (the first max_words words)", Range{1, 512});
    a->Visit(DEMOGEN_NVP(film),
             "FiLM language conditioning of the image encoder (BC-Z, RT-1): every convolution's channels "
             "are scaled and shifted by a linear function of the instruction's mean word token, so the "
             "frame is read differently under different instructions; false = the instruction reaches "
             "the image only through the transformer's attention");
    a->Visit(DEMOGEN_NVP(keypoints),
             "spatial-softmax keypoints (Levine et al. 2016, robomimic's image encoders): that many maps over "
             "the last convolution's cells, each a softmax whose expected cell position in [-1, 1]^2 becomes one "
             "more token (a learned linear map of (x, y) plus a learned embedding per keypoint), beside the cell "
             "tokens: where something is, finer than a cell; 0 = none", Range{0, 1024});
    a->Visit(DEMOGEN_NVP(dropout),
             "dropout inside the encoder layers; 0 keeps training deterministic given the seed", Range{0, 0.9});
    a->Visit(DEMOGEN_NVP(action_bins),
             "0: continuous actions, the paper's L3 loss (mean squared error); N >= 2: each of the 4 action "
             "dimensions is classified into N uniform bins over [-1, 1] with cross-entropy and decoded to "
             "the bin centre (the paper's baselines: 256, the authors' code: 3)",
             Range{0, 4096});
    a->Visit(DEMOGEN_NVP(chunk_size),
             "action chunking (ACT): the head predicts the actions of this many control steps from each "
             "frame, trained on the episode's next chunk_size actions (the last one repeated past the "
             "end); Act averages, for the current step, every prediction made in the last chunk_size "
             "steps (temporal ensembling, weights by ensemble_decay); 1 = one action per frame, as without "
             "the key", Range{1, 256});
    a->Visit(DEMOGEN_NVP(ensemble_decay),
             "with chunk_size > 1: the temporal ensemble weighs the predictions for a step, oldest first "
             "(i = 0), by exp(-ensemble_decay * i), ACT's m (0.01 there); 0 = their plain mean, larger "
             "trusts the older predictions more", Range{0, 10});
    a->Visit(DEMOGEN_NVP(pause_steps),
             "training only: a step where the demo's hand (state[0:3]) stays within pause_cm, and its gripper "
             "reading (state[3]) within pause_openness, for this many steps is a pause; a pair in a pause that the "
             "hand leaves for good (farther than pause_cm this many steps after it) is trained toward the actions "
             "that end it, and every chunk is read "
             "past such pauses, so the policy learns to go on where a demo waited (a planned move creeping into "
             "its tolerance, a step that timed out) instead of to wait; a pause to the episode's end (a hold after "
             "success) and one the hand comes back to are trained as they are; episodes without states of 4 values "
             "or more are read as they are; "
             "0 = off", Range{0, 100000});
    a->Visit(DEMOGEN_NVP(pause_cm), "with pause_steps: how far (cm) the hand may move in a pause", Range{0.0, 100.0});
    a->Visit(DEMOGEN_NVP(pause_openness), "with pause_steps: how much the gripper reading may change in a pause",
             Range{0.0, 10.0});
    a->Visit(DEMOGEN_NVP(learning_rate), "Adam learning rate", Range{1e-7, 1.0});
    a->Visit(DEMOGEN_NVP(weight_decay), "decoupled weight decay (AdamW); 0 = plain Adam", Range{0, 1});
    a->Visit(DEMOGEN_NVP(batch_size), "frame-action pairs per optimiser step", Range{1, 1 << 20});
    a->Visit(DEMOGEN_NVP(epochs), "passes over the training pairs", Range{1, 1000000});
    a->Visit(DEMOGEN_NVP(max_steps), "most optimiser steps over all epochs; 0 = no limit beyond `epochs`",
             Range{0, 1e9});
    a->Visit(DEMOGEN_NVP(patience),
             "early stopping: epochs without a lower validation loss before training ends (only with a "
             "validation set; the best validation weights are kept); 0 = never stop early",
             Range{0, 1000000});
    a->Visit(DEMOGEN_NVP(report_every), "optimiser steps between reports of loss and samples/s", Range{1, 1000000});
    a->Visit(DEMOGEN_NVP(cache_mib),
             "most MiB of resized uint8 frames held in memory; training and validation data that fit are "
             "read once, larger data is streamed every epoch in shuffled chunks of this size (the "
             "shuffle then mixes frames within a chunk)",
             Range{1, 1 << 20});
    a->Visit(DEMOGEN_NVP(seed), "seed of weight initialisation and shuffling", Range{0, 2147483647});
    a->Visit(DEMOGEN_NVP(threads),
             "intra-op threads of libtorch, set once per process (the first policy created decides; "
             "inter-op threads are set to the same). Keep 1 and run with OPENBLAS_NUM_THREADS=1: on few "
             "cores more threads make training slower, and the plugin is deterministic only with 1",
             Range{1, 256});
    a->Visit(DEMOGEN_NVP(device),
             "where the network trains and acts (\"cuda\" needs a CUDA build of libtorch and a GPU)",
             Choices{{"cpu", "cuda"}});
  }
};

}  // namespace demogen::policy_lcbc
