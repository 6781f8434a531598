// Small inline scenes for the MuJoCo backend's tests.
#pragma once

#include "demogen/scene.h"

namespace demogen::testing {

/// Floor, table (top at z = 0) and the four retaining walls of spec §2.
Scene TableScene(const std::string& name = "table");

/// TableScene plus a free box on the table ("box", joint "box_free"), a hinged door
/// ("door", joint "door_hinge"), a slider ("slider", joint "slider_y") in front of the hand's
/// start, a green goal marker site "goal" and an invisible site "hidden_marker" on the door.
Scene WorkScene();

}  // namespace demogen::testing
