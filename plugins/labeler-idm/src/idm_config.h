// labeler-idm: the plugin's configuration, a plain struct with a Serialize visitor.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "demogen/config_struct.h"

namespace demogen::labeler_idm {

/// Settings of the learned inverse dynamics model. Copyable and movable.
struct IdmConfig {
  // where and how it computes
  std::string device = "cpu";
  int threads = 1;
  // input preprocessing (as the authors' code: grayscale -> Canny edges [+ noise] -> resize)
  int image_size = 64;
  double canny_low = 50;
  double canny_high = 150;
  std::string preprocess = "canny";
  double noise_probability = 0.5;
  double noise_amount = 0.01;
  double reverse_probability = 0;
  std::vector<int64_t> reverse_negates = {0, 1, 2};
  // the network
  int window = 12;
  int action_bins = 256;
  std::string encoder = "flatten";
  bool motion_input = false;
  int motion_stride = 1;
  std::vector<int64_t> conv_channels = {16, 32, 32};
  int model_dim = 128;
  int layers = 2;
  int heads = 4;
  int feedforward_dim = 256;
  double dropout = 0.1;
  std::vector<int64_t> state_indices = {};
  double state_loss_weight = 1.0;
  // training
  int epochs = 20;
  int batch_size = 32;
  double learning_rate = 3e-4;
  double weight_decay = 1e-4;
  int train_stride = 4;
  int patience = 5;
  int64_t seed = 0;
  int cache_mb = 512;
  int report_every = 20;

  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(DEMOGEN_NVP(device), "where the network runs", Choices{{"cpu", "cuda"}});
    a->Visit(DEMOGEN_NVP(threads),
             "torch intra-op threads (process-wide; inter-op is set to 1). Keep 1 on a 2-core machine: "
             "more threads oversubscribe OpenBLAS and run 10-15x slower",
             Range{1, 256});
    a->Visit(DEMOGEN_NVP(image_size), "side in pixels of the square edge map each frame is resized to",
             Range{16, 512});
    a->Visit(DEMOGEN_NVP(canny_low), "lower hysteresis threshold of the Canny edge detector", Range{0, 1000});
    a->Visit(DEMOGEN_NVP(canny_high), "upper hysteresis threshold of the Canny edge detector", Range{0, 1000});
    a->Visit(DEMOGEN_NVP(preprocess),
             "what a frame becomes before the CNN: \"canny\" (its edge map, as the authors' code: edges bridge "
             "the look of generated and rendered frames) or \"gray\" (its grayscale image, area-averaged to "
             "image_size, which keeps motions smaller than a pixel that binary edges lose; for generators "
             "that render like the simulator)",
             Choices{{"canny", "gray"}});
    a->Visit(DEMOGEN_NVP(noise_probability),
             "training only: probability that a frame's edge map gets noise injected", Range{0, 1});
    a->Visit(DEMOGEN_NVP(noise_amount),
             "training only: fraction of the edge map's pixels flipped in a noisy frame (salt and pepper)",
             Range{0, 0.5});
    a->Visit(DEMOGEN_NVP(reverse_probability),
             "training only: probability that a window is played backwards, its transitions labelled with "
             "the forward actions with the reverse_negates dimensions negated. Position deltas reverse under "
             "time reversal and a scene's usual direction does not, so the model must read the motion (a "
             "drawer-open scene then shows closing too)",
             Range{0, 1});
    a->Visit(DEMOGEN_NVP(reverse_negates),
             "action dimensions negated in a reversed window (MetaWorld: x, y, z deltas; the gripper "
             "command is a level and keeps its value)");
    a->Visit(DEMOGEN_NVP(window),
             "frames per sliding window (the paper: 12); a window of n+1 frames predicts n actions",
             Range{2, 128});
    a->Visit(DEMOGEN_NVP(action_bins),
             "bins per action dimension, uniform over [-1, 1], trained with cross-entropy (the paper: 256, "
             "the authors' code: 3); 0 = continuous actions trained with MSE",
             Range{0, 4096});
    a->Visit(DEMOGEN_NVP(encoder),
             "how the per-frame CNN's feature maps become the frame embedding: \"flatten\" (every position "
             "its own weights) or \"keypoints\" (a spatial soft-argmax: each channel's expected image "
             "position and its mean activation, so the embedding follows where things are, whatever the "
             "scene; its last convolution keeps stride 1)",
             Choices{{"flatten", "keypoints"}});
    a->Visit(DEMOGEN_NVP(motion_input),
             "each frame's input is two channels, its edge map and the next frame's minus it, so the CNN "
             "sees the motion of every transition (the last frame's difference is zero)");
    a->Visit(DEMOGEN_NVP(motion_stride),
             "with motion_input: the difference is taken to the frame this many steps later (clamped to the "
             "last frame), so motions of a fraction of a pixel per step add up to a visible one",
             Range{1, 64});
    a->Visit(DEMOGEN_NVP(conv_channels),
             "output channels of the per-frame CNN's stride-2 convolutions (5x5 first, 3x3 after)");
    a->Visit(DEMOGEN_NVP(model_dim), "width of the frame embedding and the transformer encoder", Range{8, 2048});
    a->Visit(DEMOGEN_NVP(layers), "transformer encoder layers over the window", Range{1, 24});
    a->Visit(DEMOGEN_NVP(heads), "attention heads (must divide model_dim)", Range{1, 64});
    a->Visit(DEMOGEN_NVP(feedforward_dim), "feed-forward width of each transformer layer", Range{8, 8192});
    a->Visit(DEMOGEN_NVP(dropout), "dropout in the transformer during training", Range{0, 0.9});
    a->Visit(DEMOGEN_NVP(state_indices),
             "indices of the state vector the model regresses for each frame (empty = all of them); Label "
             "returns these dimensions, in this order");
    a->Visit(DEMOGEN_NVP(state_loss_weight),
             "weight of the state regression loss (MSE on standardised states) next to the action loss; "
             "0 = no state head, Label returns no states",
             Range{0, 1000});
    a->Visit(DEMOGEN_NVP(epochs), "most passes over the training windows", Range{1, 100000});
    a->Visit(DEMOGEN_NVP(batch_size), "windows per optimiser step", Range{1, 4096});
    a->Visit(DEMOGEN_NVP(learning_rate), "AdamW learning rate", Range{1e-7, 1});
    a->Visit(DEMOGEN_NVP(weight_decay), "AdamW weight decay", Range{0, 1});
    a->Visit(DEMOGEN_NVP(train_stride),
             "frames between the starts of consecutive training windows of an episode (1 = every window)",
             Range{1, 1000});
    a->Visit(DEMOGEN_NVP(patience),
             "with validation episodes: stop after this many epochs without a lower validation loss",
             Range{1, 100000});
    a->Visit(DEMOGEN_NVP(seed), "seeds weight initialisation, window shuffling, noise and dropout");
    a->Visit(DEMOGEN_NVP(cache_mb),
             "memory for preprocessed edge maps; a dataset that fits is preprocessed once, a larger one is "
             "streamed in blocks of this size each epoch (preprocessed again each time)",
             Range{1, 1 << 20});
    a->Visit(DEMOGEN_NVP(report_every), "optimiser steps between progress reports", Range{1, 1000000});
  }
};

}  // namespace demogen::labeler_idm
