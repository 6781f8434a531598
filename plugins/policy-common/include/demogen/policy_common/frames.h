// policy-common: camera frames to a network's square RGB input.
#pragma once

#include <cstdint>
#include <string>

#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen::policy_common {

/// Resizes `frame` (any size; 1, 3 or 4 channels: grey is replicated, alpha dropped) to
/// side x side RGB, area averaging when it shrinks and bilinear when it grows, and writes it
/// channels-first (3 planes of side * side bytes) to `out`. A frame whose pixel count does
/// not match its size, or of another channel count, is InvalidArgument naming `what`.
Status ResizeToPlanes(const Image& frame, int side, uint8_t* out, const std::string& what);

}  // namespace demogen::policy_common
