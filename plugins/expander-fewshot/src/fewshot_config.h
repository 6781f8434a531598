// expander-fewshot: the plugin's configuration, a plain struct with a Serialize visitor.
#pragma once

#include <string>
#include <vector>

#include "demogen/config_struct.h"

namespace demogen::expander_fewshot {

/// Settings of the offline few-shot expander and planner.
struct FewShotExpanderConfig {
  /// The three handwritten examples of the paper's Table 1 style, "instruction => expansion".
  /// The expander learns from them which kinds of words it emphasises, and checks at Learn
  /// that it reproduces every one.
  std::vector<std::string> examples = {
      "Black metal safety door, door close, door lock => Black metal safety door, door close, door lock, (Close), (Lock)",
      "Vertical button, reddish-brown wall => Vertical button, reddish-brown wall, (Wall)",
      "Black plate, slide back, from the side => Black plate, slide back, from the side, (Slide), (Back), (Sideways)",
  };
  /// "words = canonical words": the left side matches as an ordered subsequence within six
  /// words of a sentence (longer rules first) and is replaced by the right side.
  std::vector<std::string> synonyms = {
      // actions
      "shut = close", "closed = close", "push in = close", "turn off = close", "switch off = close",
      "clockwise = close", "twist right = close", "turn right = close", "rotate right = close",
      "counterclockwise = open", "anticlockwise = open", "twist left = open", "turn left = open", "rotate left = open",
      "pull out = open", "turn on = open", "switch on = open", "opened = open",
      "latch = lock", "secure = lock", "locked = lock", "unlatch = unlock", "unlocked = unlock", "release lock = unlock",
      "hit = press", "depress = press", "push down = press",
      "move to = reach", "go to = reach", "touch = reach",
      "shove = push", "nudge = push",
      "glide = slide", "sliding = slide",
      // objects
      "tap = faucet", "spigot = faucet", "disc = puck", "disk = puck", "hockey puck = puck", "target = goal",
      "dish = plate", "tray = plate", "shelf = cabinet", "cupboard = cabinet", "pane = window", "sash = window",
      // context
      "above = top", "overhead = top", "topdown = top", "top down = top", "barrier = wall", "obstacle = wall",
      "side = sideways", "sidewise = sideways", "laterally = sideways", "lateral = sideways",
      "backward = back", "backwards = back", "inside = into", "in = into", "past = around",
      "other side = behind", "far side = behind", "in front = front",
  };
  /// Pairs of opposite words: an antonym action mirrors the motion along the articulation.
  std::vector<std::string> antonyms = {"open = close", "lock = unlock", "into = out"};
  /// Words that carry no meaning for matching.
  std::vector<std::string> stopwords = {
      "the a an to of from and then with by for please robot gripper arm hand its it this that your you me my "
      "all way position location spot so is as using toward towards down up s all the way now",
  };
  double wall_margin = 0.03;
  double reach_margin = 0.02;

  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(DEMOGEN_NVP(examples),
             "handwritten few-shot examples, \"instruction => expansion\" with emphasised words in "
             "parentheses as in the paper's Table 1");
    a->Visit(DEMOGEN_NVP(synonyms),
             "rules \"words = canonical words\" that map a sentence onto the task vocabulary");
    a->Visit(DEMOGEN_NVP(antonyms), "pairs \"a = b\" of opposite actions and directions");
    a->Visit(DEMOGEN_NVP(stopwords), "words ignored when matching (space-separated, any number of strings)");
    a->Visit(DEMOGEN_NVP(wall_margin), "free space the planner keeps between the fingers and a wall, metres",
             Range{0, 0.5});
    a->Visit(DEMOGEN_NVP(reach_margin),
             "how far outside the hand's box a planned target may lie before the plan is refused, metres",
             Range{0, 0.5});
  }
};

}  // namespace demogen::expander_fewshot
