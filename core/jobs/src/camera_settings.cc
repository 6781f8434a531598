// The free-camera settings of the rendering jobs.
#include "camera_settings.h"

namespace demogen::core {

std::string CameraSchema() {
  return R"schema(
[width]
type = "int"
doc = "frame width in pixels (the paper uses 512)"
default = 128
min = 16
max = 512

[height]
type = "int"
doc = "frame height in pixels (the paper uses 512)"
default = 128
min = 16
max = 512

[azimuth]
type = "float"
doc = "free camera azimuth in degrees"
default = 145.0

[elevation]
type = "float"
doc = "free camera elevation in degrees"
default = -25.0
min = -90.0
max = 90.0

[distance]
type = "float"
doc = "free camera distance from lookat in metres (the paper authors' camera: 1.25)"
default = 1.25
min = 0.1
max = 10.0

[lookat]
type = "float[]"
doc = "point the free camera looks at (x, y, z) (the paper authors' camera: (0, 0.65, 0))"
default = [0.0, 0.65, 0.0]

[fovy]
type = "float"
doc = "vertical field of view in degrees"
default = 45.0
min = 5.0
max = 150.0

[high_quality]
type = "bool"
doc = "shadows and multisampling (slow on CPU)"
default = false
)schema";
}

Expected<Camera> ReadCamera(const Config& s, const std::string& section) {
  Camera camera;
  camera.width = static_cast<int>(*s.GetInt("width"));
  camera.height = static_cast<int>(*s.GetInt("height"));
  camera.azimuth = *s.GetDouble("azimuth");
  camera.elevation = *s.GetDouble("elevation");
  camera.distance = *s.GetDouble("distance");
  camera.fovy = *s.GetDouble("fovy");
  camera.high_quality = *s.GetBool("high_quality");
  auto lookat = *s.GetDoubleArray("lookat");
  if (lookat.size() != 3) return InvalidArgumentError(section + ".lookat: expected 3 numbers (x, y, z)");
  camera.lookat = {lookat[0], lookat[1], lookat[2]};
  return camera;
}

}  // namespace demogen::core
