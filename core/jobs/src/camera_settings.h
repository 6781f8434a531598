// The free-camera settings the jobs that render share (not installed).
#pragma once

#include <string>

#include "demogen/config.h"
#include "demogen/scene.h"
#include "demogen/status.h"

namespace demogen::core {

/// The schema entries of a rendering job's camera: width, height, azimuth, elevation,
/// distance, lookat, fovy, high_quality (the paper's free camera by default).
std::string CameraSchema();

/// The camera a job section describes; `section` names it in errors ("collect").
Expected<Camera> ReadCamera(const Config& config, const std::string& section);

}  // namespace demogen::core
