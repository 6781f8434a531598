// The camera of a dataset's frames as JSON metadata.
#include "demogen/core/data/camera_metadata.h"

#include <nlohmann/json.hpp>

namespace demogen::core::data {
namespace {

Expected<Camera> FromJson(const nlohmann::json& j) {
  if (!j.is_object()) return InvalidArgumentError("camera metadata is not a JSON object");
  Camera c;
  auto number = [&](const char* key, double* out) -> Status {
    auto it = j.find(key);
    if (it == j.end() || !it->is_number()) return InvalidArgumentError(std::string("camera metadata: '") + key + "' is missing or not a number");
    *out = it->get<double>();
    return OkStatus();
  };
  DEMOGEN_RETURN_IF_ERROR(number("azimuth", &c.azimuth));
  DEMOGEN_RETURN_IF_ERROR(number("elevation", &c.elevation));
  DEMOGEN_RETURN_IF_ERROR(number("distance", &c.distance));
  DEMOGEN_RETURN_IF_ERROR(number("fovy", &c.fovy));
  for (const char* key : {"width", "height"}) {
    auto it = j.find(key);
    if (it == j.end() || !it->is_number_integer() || it->get<int>() <= 0) {
      return InvalidArgumentError(std::string("camera metadata: '") + key + "' is missing or not a positive integer");
    }
  }
  c.width = j["width"].get<int>();
  c.height = j["height"].get<int>();
  auto lookat = j.find("lookat");
  if (lookat == j.end() || !lookat->is_array() || lookat->size() != 3 || !(*lookat)[0].is_number() ||
      !(*lookat)[1].is_number() || !(*lookat)[2].is_number()) {
    return InvalidArgumentError("camera metadata: 'lookat' is missing or not 3 numbers");
  }
  c.lookat = {(*lookat)[0].get<double>(), (*lookat)[1].get<double>(), (*lookat)[2].get<double>()};
  // written before high_quality was recorded: the fast renders every job made then
  auto hq = j.find("high_quality");
  if (hq != j.end() && !hq->is_boolean()) return InvalidArgumentError("camera metadata: 'high_quality' is not true or false");
  c.high_quality = hq != j.end() && hq->get<bool>();
  return c;
}

}  // namespace

std::string CameraJson(const Camera& camera, std::string_view name) {
  nlohmann::ordered_json j = {{"name", std::string(name)},
                              {"width", camera.width},
                              {"height", camera.height},
                              {"azimuth", camera.azimuth},
                              {"elevation", camera.elevation},
                              {"distance", camera.distance},
                              {"lookat", camera.lookat},
                              {"fovy", camera.fovy},
                              {"high_quality", camera.high_quality}};
  return j.dump();
}

Expected<Camera> ParseCameraJson(std::string_view json) {
  nlohmann::json j = nlohmann::json::parse(json, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return InvalidArgumentError("camera metadata is not valid JSON: " + std::string(json));
  return FromJson(j);
}

Expected<std::optional<Camera>> CameraOfEnvArgs(std::string_view env_args, std::string_view name) {
  nlohmann::json j = nlohmann::json::parse(env_args, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return InvalidArgumentError("env_args is not a JSON object");
  auto kwargs = j.find("env_kwargs");
  if (kwargs == j.end() || !kwargs->is_object()) return std::optional<Camera>();
  auto camera = kwargs->find("camera");
  if (camera == kwargs->end()) return std::optional<Camera>();
  if (camera->is_object() && camera->contains("name")) {
    const auto& n = (*camera)["name"];
    if (!n.is_string()) return InvalidArgumentError("env_args: env_kwargs.camera.name is not a string");
    if (n.get<std::string>() != name) return std::optional<Camera>();
  }
  auto parsed = FromJson(*camera);
  if (!parsed.ok()) return parsed.status().WithPrefix("env_args: env_kwargs.camera");
  return std::optional<Camera>(*parsed);
}

}  // namespace demogen::core::data
