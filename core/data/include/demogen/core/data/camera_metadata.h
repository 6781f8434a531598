// demogen/core/data/camera_metadata.h: the camera that rendered a dataset's or a frames file's
// frames, as JSON metadata, so a labeler can lift image points to 3-D.
//
// A collected dataset records it in env_args' env_kwargs.camera (with the camera's name, the
// obs/<name>_image key it wrote); a frames file and a labelled dataset do the same.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen::core::data {

/// {"name", "width", "height", "azimuth", "elevation", "distance", "lookat", "fovy",
/// "high_quality"} as JSON object text.
std::string CameraJson(const Camera& camera, std::string_view name);

/// Parses what CameraJson wrote. InvalidArgument naming the field that is missing or mistyped.
Expected<Camera> ParseCameraJson(std::string_view json);

/// The camera env_args' env_kwargs.camera describes when its name is `name` (or it has no name);
/// nullopt when env_args records no camera or another one. InvalidArgument when env_args is not
/// JSON or its camera is malformed.
Expected<std::optional<Camera>> CameraOfEnvArgs(std::string_view env_args, std::string_view name);

}  // namespace demogen::core::data
