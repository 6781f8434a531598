// expander-openai: the plugin's configuration, a plain struct with a Serialize visitor.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "demogen/config_struct.h"

namespace demogen::expander_openai {

/// The three handwritten few-shot examples the plugin ships (the paper gives its VLM three).
/// Each is one JSON object: the instruction, the expansion in the style of the paper's
/// Table 1 (`expanded`, `objects`, `actions`, `context`), and optionally the compact `scene`
/// the example's `plan` was written for (the format of the scene the plugin sends, see
/// DescribeScene) and the `plan` itself ({"steps": [...], "rationale": "..."}).
inline std::vector<std::string> DefaultExamples() {
  return {
      // a context word (a wall) changes the approach
      R"j({"instruction": "Vertical button, reddish-brown wall",)j"
      R"j( "expanded": "Vertical button, reddish-brown wall, (Wall)",)j"
      R"j( "objects": ["button"], "actions": ["press"], "context": ["wall"],)j"
      R"j( "scene": {"name": "button-press-wall", "hand": [0, 0.4, 0.2],)j"
      R"j( "bodies": [{"name": "box", "pos": [0, 0.9, 0.115], "bounds": {"min": [-0.08, 0.8, 0.03], "max": [0.08, 0.92, 0.2]}},)j"
      R"j( {"name": "button", "parent": "box", "pos": [0, 0.9, 0.115],)j"
      R"j( "joints": [{"name": "btnbox_joint", "type": "slide", "axis": [0, -1, 0], "range": [-0.085, 0]}]},)j"
      R"j( {"name": "wall", "pos": [0.1, 0.6, 0], "bounds": {"min": [0, 0.59, 0], "max": [0.2, 0.61, 0.15]}}],)j"
      R"j( "sites": [{"name": "button_face", "pos": [0, 0.707, 0.115]}]},)j"
      R"j( "plan": {"steps": [)j"
      R"j({"primitive": "move", "entity": "button_face", "offset": [0, -0.1, 0.2], "gripper": 1, "gain": 15, "tolerance": 0.02, "max_steps": 100},)j"
      R"j( {"primitive": "descend", "entity": "button_face", "offset": [0, -0.03, 0], "gripper": 1, "gain": 15, "tolerance": 0.02, "max_steps": 100},)j"
      R"j( {"primitive": "press", "entity": "button_face", "offset": [0, 0.06, 0], "gripper": 1, "gain": 15, "tolerance": 0.01, "max_steps": 150}],)j"
      R"j( "rationale": "rise over the wall the scene reports, come down in front of the button face, then press along the button's slide axis"}})j",
      // two actions on one object, each emphasised
      R"j({"instruction": "Black metal safety door, door close, door lock",)j"
      R"j( "expanded": "Black metal safety door, door close, door lock, (Close), (Lock)",)j"
      R"j( "objects": ["door"], "actions": ["close", "lock"], "context": [],)j"
      R"j( "scene": {"name": "door-close-lock", "hand": [0, 0.6, 0.2],)j"
      R"j( "bodies": [{"name": "door", "pos": [0, 0.85, 0.15]},)j"
      R"j( {"name": "door_link", "parent": "door", "pos": [0.35, 0.85, 0.15],)j"
      R"j( "joints": [{"name": "doorjoint", "type": "hinge", "axis": [0, 0, 1], "range": [-1.57, 0]}]},)j"
      R"j( {"name": "lock_link", "parent": "door_link", "pos": [0, 0.732, 0.211],)j"
      R"j( "joints": [{"name": "lock_joint", "type": "hinge", "axis": [1, 0, 0], "range": [0, 1.57]}]}],)j"
      R"j( "sites": [{"name": "handle", "pos": [-0.15, 0.58, 0.15]}, {"name": "lockStartLock", "pos": [0, 0.692, 0.211]}]},)j"
      R"j( "plan": {"steps": [)j"
      R"j({"primitive": "move", "entity": "handle", "offset": [-0.06, -0.02, 0.1], "gripper": -1, "gain": 10, "tolerance": 0.02, "max_steps": 100},)j"
      R"j( {"primitive": "descend", "entity": "handle", "offset": [-0.06, -0.02, 0], "gripper": -1, "gain": 10, "tolerance": 0.02, "max_steps": 100},)j"
      R"j( {"primitive": "push", "entity": "handle", "offset": [0.2, 0.25, 0], "gripper": -1, "gain": 10, "tolerance": 0.03, "max_steps": 200},)j"
      R"j( {"primitive": "move", "entity": "lockStartLock", "offset": [-0.02, -0.02, 0.1], "gripper": 1, "gain": 25, "tolerance": 0.02, "max_steps": 100},)j"
      R"j( {"primitive": "press", "entity": "lockStartLock", "offset": [-0.02, -0.02, -0.08], "gripper": 1, "gain": 25, "tolerance": 0.02, "max_steps": 150}],)j"
      R"j( "rationale": "push the open door shut about its vertical hinge from behind the handle, then press the lock lever down about its horizontal hinge"}})j",
      // an action with a direction and a context word for the side approach
      R"j({"instruction": "Black plate in the goal net, slide back, from the side",)j"
      R"j( "expanded": "Black plate in the goal net, slide back, from the side, (Slide back), (Side)",)j"
      R"j( "objects": ["plate"], "actions": ["slide back"], "context": ["side"],)j"
      R"j( "scene": {"name": "plate-slide-back-side", "hand": [-0.25, 0.6, 0.2],)j"
      R"j( "bodies": [{"name": "goal_net", "pos": [-0.3, 0.6, 0], "bounds": {"min": [-0.4, 0.5, 0], "max": [-0.2, 0.7, 0.1]}},)j"
      R"j( {"name": "plate", "pos": [-0.3, 0.6, 0], "joints": [{"name": "plate_x", "type": "slide", "axis": [1, 0, 0]},)j"
      R"j( {"name": "plate_y", "type": "slide", "axis": [0, 1, 0]}]}],)j"
      R"j( "sites": [{"name": "plate_center", "pos": [-0.3, 0.6, 0.015]}, {"name": "goal", "pos": [-0.15, 0.6, 0.015]}]},)j"
      R"j( "plan": {"steps": [)j"
      R"j({"primitive": "move", "entity": "plate_center", "offset": [-0.06, 0, 0.1], "gripper": 1, "gain": 10, "tolerance": 0.02, "max_steps": 100},)j"
      R"j( {"primitive": "descend", "entity": "plate_center", "offset": [-0.06, 0, 0.01], "gripper": 1, "gain": 10, "tolerance": 0.02, "max_steps": 100},)j"
      R"j( {"primitive": "slide", "entity": "goal", "offset": [-0.06, 0, 0.01], "gripper": 1, "gain": 10, "tolerance": 0.02, "max_steps": 200}],)j"
      R"j( "rationale": "come down beside the plate on the lateral axis, then slide it out of the net along +x to the goal"}})j",
  };
}

/// Settings of the OpenAI-compatible expander. Nothing here is used before the first call, so
/// creating the plugin never contacts the server.
struct OpenAiExpanderConfig {
  std::string endpoint = "http://127.0.0.1:8080/v1";
  std::string model = "glm-4-0520";
  std::string api_key_env = "OPENAI_API_KEY";
  double timeout_s = 120;
  double connect_timeout_s = 10;
  int max_retries = 3;
  double backoff_initial_s = 0.5;
  double backoff_max_s = 8;
  double retry_after_max_s = 60;
  double temperature = 0.2;
  int max_tokens = 1024;
  int64_t seed = -1;
  bool json_mode = true;
  int max_instruction_chars = 4000;
  std::vector<std::string> examples = DefaultExamples();
  std::string examples_file;

  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(DEMOGEN_NVP(endpoint),
             "base URL of an OpenAI-compatible API (GLM-4, llama.cpp server, Ollama, vLLM); "
             "requests go to <endpoint>/chat/completions");
    a->Visit(DEMOGEN_NVP(model), "model name sent with every request");
    a->Visit(DEMOGEN_NVP(api_key_env),
             "name of the environment variable holding the API key, read at each call; an unset "
             "or empty variable sends no Authorization header (local servers)");
    a->Visit(DEMOGEN_NVP(timeout_s), "limit on one whole HTTP request in seconds",
             Range{0.001, 3600});
    a->Visit(DEMOGEN_NVP(connect_timeout_s), "limit on connecting to the server in seconds",
             Range{0.001, 600});
    a->Visit(DEMOGEN_NVP(max_retries),
             "retries after a connection error, a timeout, HTTP 429 or 5xx (other 4xx: none)",
             Range{0, 20});
    a->Visit(DEMOGEN_NVP(backoff_initial_s),
             "wait before the first retry in seconds; doubles with each retry", Range{0, 600});
    a->Visit(DEMOGEN_NVP(backoff_max_s), "cap on the exponential backoff in seconds", Range{0, 600});
    a->Visit(DEMOGEN_NVP(retry_after_max_s),
             "cap in seconds on a wait the server asks for with Retry-After", Range{0, 3600});
    a->Visit(DEMOGEN_NVP(temperature), "sampling temperature", Range{0, 2});
    a->Visit(DEMOGEN_NVP(max_tokens), "limit on the tokens of one reply", Range{1, 1 << 20});
    a->Visit(DEMOGEN_NVP(seed), "sampling seed sent as \"seed\" when >= 0 (servers may ignore it)",
             Range{-1});
    a->Visit(DEMOGEN_NVP(json_mode),
             "ask for a JSON reply with response_format {\"type\": \"json_object\"}; turn off for "
             "servers that reject the field (replies in ```json fences are accepted either way)");
    a->Visit(DEMOGEN_NVP(max_instruction_chars),
             "longest instruction sent to the model; longer ones are InvalidArgument",
             Range{1, 1 << 20});
    a->Visit(DEMOGEN_NVP(examples),
             "few-shot examples, each one JSON object: instruction, expanded, objects, actions, "
             "context, and optionally scene and plan ({\"steps\": [...], \"rationale\": ...})");
    a->Visit(DEMOGEN_NVP(examples_file),
             "path of a JSON file holding an array of examples (the format of `examples`); when "
             "set it replaces `examples`; relative paths are taken from the working directory");
  }
};

}  // namespace demogen::expander_openai
