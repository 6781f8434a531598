// labeler-idm: checkpoint header, file layout and compatibility.
#include "idm_checkpoint.h"

#include <fstream>
#include <iterator>
#include <sstream>

#include <nlohmann/json.hpp>

namespace demogen::labeler_idm {
namespace {

constexpr const char* kMagic = "demogen labeler-idm checkpoint v1";

template <typename T>
std::string Text(const T& v) {
  return nlohmann::json(v).dump();
}

}  // namespace

Status WriteCheckpoint(const std::string& path, const CheckpointHeader& h, const std::string& weights) {
  const IdmArchitecture& a = h.architecture;
  nlohmann::ordered_json json = {
      {"architecture",
       {{"name", a.name},
        {"image_size", a.image_size},
        {"encoder", a.encoder},
        {"motion_input", a.motion_input},
        {"motion_stride", a.motion_stride},
        {"conv_channels", a.conv_channels},
        {"model_dim", a.model_dim},
        {"layers", a.layers},
        {"heads", a.heads},
        {"feedforward_dim", a.feedforward_dim},
        {"window", a.window},
        {"action_bins", a.action_bins},
        {"action_dims", a.action_dims},
        {"state_dims", a.state_dims}}},
      {"canny_low", h.canny_low},
      {"canny_high", h.canny_high},
      {"preprocess", h.preprocess},
      {"frame_width", h.frame_width},
      {"frame_height", h.frame_height},
      {"state_indices", h.state_indices},
      {"state_mean", h.state_mean},
      {"state_std", h.state_std}};
  const std::string header = json.dump();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << kMagic << "\n" << header.size() << "\n" << header;
  out.write(weights.data(), static_cast<std::streamsize>(weights.size()));
  out.close();
  if (!out) return UnavailableError("cannot write the labeler-idm checkpoint " + path);
  return OkStatus();
}

Expected<CheckpointFile> ReadCheckpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError("cannot open the checkpoint " + path);
  const std::string not_ours = path + " is not a labeler-idm checkpoint: ";
  std::string magic, length_line;
  std::getline(in, magic);
  if (!in || magic != kMagic) return InvalidArgumentError(not_ours + "its first line is not \"" + std::string(kMagic) + "\"");
  std::getline(in, length_line);
  size_t length = 0;
  try {
    length = std::stoul(length_line);
  } catch (...) {
    return InvalidArgumentError(not_ours + "no header length on line 2");
  }
  if (length > (64u << 20)) return InvalidArgumentError(not_ours + "a header of " + length_line + " bytes");
  std::string header(length, '\0');
  in.read(header.data(), static_cast<std::streamsize>(length));
  if (static_cast<size_t>(in.gcount()) != length) return InvalidArgumentError(not_ours + "truncated header");
  nlohmann::json json = nlohmann::json::parse(header, nullptr, /*allow_exceptions=*/false);
  if (json.is_discarded() || !json.is_object()) return InvalidArgumentError(not_ours + "the header is not JSON");

  CheckpointFile file;
  try {
    CheckpointHeader& h = file.header;
    const nlohmann::json& a = json.at("architecture");
    h.architecture.name = a.at("name").get<std::string>();
    h.architecture.image_size = a.at("image_size").get<int>();
    // checkpoints from before the encoder choice hold the flatten encoder on single frames
    h.architecture.encoder = a.value("encoder", std::string("flatten"));
    h.architecture.motion_input = a.value("motion_input", false);
    h.architecture.motion_stride = a.value("motion_stride", 1);
    h.architecture.conv_channels = a.at("conv_channels").get<std::vector<int64_t>>();
    h.architecture.model_dim = a.at("model_dim").get<int>();
    h.architecture.layers = a.at("layers").get<int>();
    h.architecture.heads = a.at("heads").get<int>();
    h.architecture.feedforward_dim = a.at("feedforward_dim").get<int>();
    h.architecture.window = a.at("window").get<int>();
    h.architecture.action_bins = a.at("action_bins").get<int>();
    h.architecture.action_dims = a.at("action_dims").get<int>();
    h.architecture.state_dims = a.at("state_dims").get<int>();
    h.canny_low = json.at("canny_low").get<double>();
    h.canny_high = json.at("canny_high").get<double>();
    h.preprocess = json.value("preprocess", std::string("canny"));  // older checkpoints: edge maps
    h.frame_width = json.at("frame_width").get<int>();
    h.frame_height = json.at("frame_height").get<int>();
    h.state_indices = json.at("state_indices").get<std::vector<int64_t>>();
    h.state_mean = json.at("state_mean").get<std::vector<double>>();
    h.state_std = json.at("state_std").get<std::vector<double>>();
  } catch (const std::exception& e) {
    return InvalidArgumentError(not_ours + "bad header (" + e.what() + ")");
  }
  const CheckpointHeader& h = file.header;
  const auto states = static_cast<size_t>(h.architecture.state_dims);
  if (h.state_indices.size() != states || h.state_mean.size() != states || h.state_std.size() != states) {
    return InvalidArgumentError(not_ours + "state_dims " + std::to_string(states) + " but " +
                                std::to_string(h.state_indices.size()) + " state indices, " +
                                std::to_string(h.state_mean.size()) + " means, " + std::to_string(h.state_std.size()) +
                                " deviations");
  }
  if (h.architecture.action_dims < 1 || h.frame_width < 1 || h.frame_height < 1) {
    return InvalidArgumentError(not_ours + "no action dimensions or frame size in the header");
  }
  file.weights.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (file.weights.empty()) return InvalidArgumentError(not_ours + "no weights after the header");
  return file;
}

Status CheckCompatible(const CheckpointHeader& expected, const CheckpointHeader& found, const std::string& path) {
  const IdmArchitecture& e = expected.architecture;
  const IdmArchitecture& f = found.architecture;
  auto differs = [&](const std::string& what, const std::string& theirs, const std::string& ours) {
    return InvalidArgumentError("checkpoint " + path + " was made with " + what + " " + theirs +
                                ", this labeler is configured with " + what + " " + ours +
                                "; configure labeler-idm as the checkpoint was trained, or train a new one");
  };
  if (f.name != e.name) return differs("architecture", f.name, e.name);
  if (f.window != e.window) return differs("window", Text(f.window), Text(e.window));
  if (f.action_bins != e.action_bins) return differs("action_bins", Text(f.action_bins), Text(e.action_bins));
  if (f.image_size != e.image_size) return differs("image_size", Text(f.image_size), Text(e.image_size));
  if (f.encoder != e.encoder) return differs("encoder", Text(f.encoder), Text(e.encoder));
  if (f.motion_input != e.motion_input) return differs("motion_input", Text(f.motion_input), Text(e.motion_input));
  if (f.motion_input && f.motion_stride != e.motion_stride) {
    return differs("motion_stride", Text(f.motion_stride), Text(e.motion_stride));
  }
  if (f.conv_channels != e.conv_channels) return differs("conv_channels", Text(f.conv_channels), Text(e.conv_channels));
  if (f.model_dim != e.model_dim) return differs("model_dim", Text(f.model_dim), Text(e.model_dim));
  if (f.layers != e.layers) return differs("layers", Text(f.layers), Text(e.layers));
  if (f.heads != e.heads) return differs("heads", Text(f.heads), Text(e.heads));
  if (f.feedforward_dim != e.feedforward_dim) {
    return differs("feedforward_dim", Text(f.feedforward_dim), Text(e.feedforward_dim));
  }
  if (found.preprocess != expected.preprocess) {
    return differs("preprocess", Text(found.preprocess), Text(expected.preprocess));
  }
  if (found.canny_low != expected.canny_low) return differs("canny_low", Text(found.canny_low), Text(expected.canny_low));
  if (found.canny_high != expected.canny_high) {
    return differs("canny_high", Text(found.canny_high), Text(expected.canny_high));
  }
  // a state head, and which state dimensions it regresses (empty configured indices = all)
  const bool expect_states = e.state_dims != 0;
  if ((f.state_dims != 0) != expect_states) {
    return differs("a state head", f.state_dims != 0 ? "(state_dims " + Text(f.state_dims) + ")" : "absent",
                   expect_states ? "(state_loss_weight > 0)" : "absent (state_loss_weight = 0)");
  }
  if (expect_states && !expected.state_indices.empty() && found.state_indices != expected.state_indices) {
    return differs("state_indices", Text(found.state_indices), Text(expected.state_indices));
  }
  return OkStatus();
}

}  // namespace demogen::labeler_idm
