// labeler-pose: the plugin's configuration, a plain struct with a Serialize visitor.
#pragma once

#include <cstdint>
#include <string>

#include "demogen/config_struct.h"

namespace demogen::labeler_pose {

/// Settings of the hand-tracking labeler and of its pose-oracle ablation. Copyable and movable.
struct PoseConfig {
  // where and how it computes
  std::string device = "cpu";
  int threads = 1;
  int64_t seed = 0;
  // the hand detector
  int image_size = 128;
  int channels = 32;
  int frame_stride = 5;
  int batch_size = 32;
  double learning_rate = 1e-3;
  int epochs = 30;
  int64_t max_steps = 0;
  int patience = 4;
  int shift = 8;
  double heatmap_sigma = 4.0;
  int64_t cache_mib = 3072;
  int64_t report_every = 50;
  double min_confidence = 0.5;
  // the trajectory -> action model
  int window = 6;
  int smooth = 3;
  int history = 0;
  int history_stride = 5;
  int response_hidden = 256;
  int response_epochs = 20;
  std::string response_target = "mocap";
  double mocap_offset_cm = 3.0;
  bool lead_on_seen = false;
  bool response_play = true;
  double lateral_noise_cm = 0.3;
  double depth_noise_cm = 1.5;
  double depth_drift_cm = 0.0;
  double drift_frames = 25.0;
  double openness_noise = 0.0;
  bool mirror_xy = true;
  std::string detector_from;

  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(DEMOGEN_NVP(device), "\"cpu\" or \"cuda\" (a libtorch built with CUDA)");
    a->Visit(DEMOGEN_NVP(threads), "libtorch intra-op threads (1 is fastest on a 2-core machine)", Range{1, 256});
    a->Visit(DEMOGEN_NVP(seed), "seed of weight initialisation, shuffles and augmentation", Range{0, 2147483647});
    a->Visit(DEMOGEN_NVP(image_size),
             "side in pixels of the detector's square input: every frame is resized to it (128: one control step "
             "moves the hand about a pixel at the paper's camera)",
             Range{32, 512});
    a->Visit(DEMOGEN_NVP(channels), "convolution width of the detector's first layers (the later ones are twice it)",
             Range{4, 256});
    a->Visit(DEMOGEN_NVP(frame_stride), "the detector trains on every frame_stride-th frame of each training episode",
             Range{1, 1000});
    a->Visit(DEMOGEN_NVP(batch_size), "frames per detector optimiser step", Range{1, 4096});
    a->Visit(DEMOGEN_NVP(learning_rate), "Adam learning rate of both networks", Range{1e-7, 1.0});
    a->Visit(DEMOGEN_NVP(epochs), "passes of the detector over its training frames", Range{1, 100000});
    a->Visit(DEMOGEN_NVP(max_steps), "most detector optimiser steps; 0 = no limit beyond `epochs`", Range{0, 1000000000});
    a->Visit(DEMOGEN_NVP(patience),
             "detector epochs without a lower validation loss before training stops (needs validation episodes); 0 = "
             "never",
             Range{0, 100000});
    a->Visit(DEMOGEN_NVP(shift),
             "training augmentation: each batch is shifted by up to this many pixels (labels with it), so the detector "
             "finds the hand wherever it is",
             Range{0, 64});
    a->Visit(DEMOGEN_NVP(heatmap_sigma), "spread in input pixels of the Gaussian heatmap the detector is trained toward",
             Range{0.5, 64.0});
    a->Visit(DEMOGEN_NVP(cache_mib),
             "memory for the detector's resized training frames; with more frames than fit, frame_stride is raised "
             "until they do",
             Range{16, 1 << 20});
    a->Visit(DEMOGEN_NVP(report_every), "detector optimiser steps between reports", Range{1, 1000000});
    a->Visit(DEMOGEN_NVP(min_confidence),
             "a frame whose heatmap holds less than this share of its mass within 2 heatmap_sigma of the found "
             "position is taken as the hand hidden (behind a door leaf, say): its position is interpolated from the "
             "nearest frames where the hand was seen (when no frame reaches it, every detection is used as it "
             "is); 0 = trust every frame",
             Range{0.0, 1.0});
    a->Visit(DEMOGEN_NVP(window),
             "the trajectory -> action model reads frames t - window ... t + window + 1 around transition t",
             Range{1, 64});
    a->Visit(DEMOGEN_NVP(smooth),
             "half-width in frames of the moving average over the lifted hand trajectory (0 = none), the same in "
             "training and labelling",
             Range{0, 64});
    a->Visit(DEMOGEN_NVP(history),
             "earlier frames, history_stride apart before the window, that the trajectory -> action model also reads: "
             "how the hand came to where it is (one that stopped short after moving fast was blocked and may still be "
             "pushed: a press, a part at its limit; one that slowed down was brought to rest); 0 = the window alone",
             Range{0, 64});
    a->Visit(DEMOGEN_NVP(history_stride), "frames between the history frames", Range{1, 64});
    a->Visit(DEMOGEN_NVP(response_hidden), "hidden width of the trajectory -> action model's two layers", Range{8, 8192});
    a->Visit(DEMOGEN_NVP(response_epochs), "passes of the trajectory -> action model over the training transitions",
             Range{1, 10000});
    a->Visit(DEMOGEN_NVP(response_target),
             "what the trajectory -> action model predicts for each transition: \"action\" (the action itself) or "
             "\"mocap\" (where the mocap target stands after the action relative to the hand, the actions then being "
             "those that keep a mocap started at the first frame's hand there: a labelled error moves one action and "
             "never adds up along the video, so the labelled motion ends where the tracked hand does; chosen on the replay "
             "of few-shot generated demos)",
             Choices{{"action", "mocap"}});
    a->Visit(DEMOGEN_NVP(mocap_offset_cm),
             "with response_target = \"mocap\": the mocap's lead on the hand, per axis, is clamped to this in training "
             "(a hand held against a part lets the mocap run far ahead of it, which no video shows); the labels "
             "push a blocked hand with at most this lead",
             Range{0.1, 100.0});
    a->Visit(DEMOGEN_NVP(lead_on_seen),
             "with response_target = \"mocap\": train toward the true mocap's lead on the track as the model reads it "
             "(noised and smoothed) instead of on the true hand, so that the lead labelling adds to the tracked hand "
             "takes the reading's error back out rather than passing it into the actions");
    a->Visit(DEMOGEN_NVP(response_play),
             "train the trajectory -> action model on robot-play episodes (provenance \"play\") too; false = on the "
             "demonstrations only, play then teaching the detector alone (play's random actions are not the "
             "purposeful motions a video shows)");
    a->Visit(DEMOGEN_NVP(lateral_noise_cm),
             "training augmentation of the trajectory -> action model: noise across the view (cm) added to the true "
             "hand positions, as the detector's image error is",
             Range{0.0, 100.0});
    a->Visit(DEMOGEN_NVP(depth_noise_cm),
             "the same along the view direction, where one camera sees least (cm); the pose oracle trains with none",
             Range{0.0, 100.0});
    a->Visit(DEMOGEN_NVP(depth_drift_cm),
             "training augmentation of the trajectory -> action model: a slow drift along the view direction (cm, "
             "its standard deviation), as the detector's depth wanders in a scene it never trained on; 0 = none",
             Range{0.0, 100.0});
    a->Visit(DEMOGEN_NVP(drift_frames), "frames over which the correlation of either drift falls to 1/e",
             Range{1.0, 10000.0});
    a->Visit(DEMOGEN_NVP(openness_noise),
             "training augmentation of the trajectory -> action model: a slow drift of the gripper openness (its "
             "standard deviation), as the detector's reading of the fingers wanders with where the hand is in a "
             "scene it never trained on, so that only a change as fast as the fingers move reads as a gripper "
             "action; 0 = none",
             Range{0.0, 1.0});
    a->Visit(DEMOGEN_NVP(mirror_xy),
             "train the trajectory -> action model on every episode also mirrored in x, in y and in both (positions "
             "and actions negated together; the free hand's response is symmetric in them, unlike z under gravity), "
             "so that a hand that does not move carries no direction the few-shot tasks happened to push in; labels "
             "are then the mean over the four mirrors, exactly symmetric");
    a->Visit(DEMOGEN_NVP(detector_from),
             "a labeler-pose checkpoint folder whose detector is reused as it is: Train then fits only the trajectory "
             "-> action model (an ablation of its settings without training the detector again); empty = train both");
  }
};

}  // namespace demogen::labeler_pose
