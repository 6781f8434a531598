// plugin.cc: declares the Bullet simulator to the host.
#include "bullet_config.h"
#include "bullet_simulator.h"
#include "demogen/plugin.h"

DEMOGEN_PLUGIN(demogen::bullet::BulletSimulator, demogen::Simulator, demogen::bullet::BulletConfig,
               "simulator-bullet", "1.0.0",
               "Bullet 3 physics (double precision) for task scenes, MuJoCo-calibrated gripper",
               DEMOGEN_PLUGIN_FLAG_DETERMINISTIC);
DEMOGEN_PLUGIN_LIBRARY();
