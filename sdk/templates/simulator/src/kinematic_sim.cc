// acme.kinematic-sim: a kinematic Simulator. The hand follows the mocap target with a
// first-order lag, the fingers open and close, nothing else moves; frames draw sites, body
// origins and the hand through the requested camera.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "demogen/camera_model.h"
#include "demogen/kinematics.h"
#include "demogen/plugin.h"
#include "demogen/simulator.h"

namespace acme {

struct KinematicConfig {
  double hand_lag = 0.5;     // share of the distance to the mocap target closed per substep
  double finger_speed = 0.2;  // share of the finger travel per substep
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(DEMOGEN_NVP(hand_lag), "share of the distance to the mocap target the hand closes per substep",
             demogen::Range{0.01, 1.0});
    a->Visit(DEMOGEN_NVP(finger_speed), "share of the finger travel per substep", demogen::Range{0.01, 1.0});
  }
};

constexpr const char* kBackend = "acme.kinematic-sim";

class KinematicSim final : public demogen::Simulator {
 public:
  KinematicSim(demogen::HostContext&, KinematicConfig config) : config_(config) {}

  demogen::Status Build(const demogen::Scene& scene) override {
    built_ = running_ = false;
    for (size_t i = 0; i < scene.bodies.size(); ++i) {
      const auto& body = scene.bodies[i];
      if (body.parent.empty()) continue;
      bool earlier = false;
      for (size_t k = 0; k < i; ++k) earlier = earlier || scene.bodies[k].name == body.parent;
      if (!earlier) {
        return demogen::InvalidArgumentError("body '" + body.name + "': parent '" + body.parent +
                                             "' is not a body listed before it");
      }
    }
    scene_ = scene;
    built_ = true;
    return demogen::OkStatus();
  }

  demogen::Status Reset(const demogen::Layout& layout) override {
    if (!built_) return demogen::FailedPreconditionError("Reset before Build");
    world_ = demogen::ApplyLayout(scene_, layout);
    poses_ = demogen::WorldPoses(world_);
    hand_ = Clip(layout.mocap);
    mocap_ = hand_;
    openness_ = 1.0;  // open
    grip_ = -1.0;
    time_ = 0;
    running_ = true;
    return demogen::OkStatus();
  }

  demogen::Status Step(const demogen::Control& control) override {
    if (!running_) return demogen::FailedPreconditionError("Step before Reset");
    for (double v : {control.mocap[0], control.mocap[1], control.mocap[2], control.grip}) {
      if (!std::isfinite(v)) return demogen::InvalidArgumentError("a non-finite control value");
    }
    mocap_ = Clip(control.mocap);
    grip_ = std::clamp(control.grip, -1.0, 1.0);
    const double target_openness = (1.0 - grip_) / 2.0;  // -1 open (1), +1 closed (0)
    for (int s = 0; s < std::max(1, world_.physics.substeps); ++s) {
      for (int k = 0; k < 3; ++k) hand_[k] += config_.hand_lag * (mocap_[k] - hand_[k]);
      openness_ += std::clamp(target_openness - openness_, -config_.finger_speed, config_.finger_speed);
      time_ += world_.physics.timestep;
    }
    return demogen::OkStatus();
  }

  demogen::Expected<demogen::Readout> Read() const override {
    if (!running_) return demogen::FailedPreconditionError("Read before Reset");
    demogen::Readout r;
    r.time = time_;
    r.hand = hand_;
    // fingertips below the hand, apart by up to 0.1 m (MetaWorld's openness 1 when open)
    const double half = 0.05 * openness_;
    const double z = hand_[2] - world_.gripper.tip_offset;
    r.right_tip = {hand_[0], hand_[1] - half, z};
    r.left_tip = {hand_[0], hand_[1] + half, z};
    for (const auto& site : world_.sites) r.sites.push_back(SitePosition(site));
    for (size_t i = 0; i < world_.bodies.size(); ++i) {
      for (const auto& joint : world_.bodies[i].joints) {
        if (joint.type == demogen::JointType::kFree) {
          const auto& p = poses_[i];
          r.joints.insert(r.joints.end(), {p.pos[0], p.pos[1], p.pos[2], p.quat[0], p.quat[1], p.quat[2], p.quat[3]});
        } else {
          r.joints.push_back(joint.initial);
        }
      }
    }
    r.bodies = poses_;
    return r;
  }

  demogen::Expected<demogen::Image> Render(const demogen::Camera& camera) override {
    if (!running_) return demogen::FailedPreconditionError("Render before Reset");
    if (camera.width <= 0 || camera.height <= 0 || camera.width > 4096 || camera.height > 4096) {
      return demogen::InvalidArgumentError("a camera of " + std::to_string(camera.width) + "x" +
                                           std::to_string(camera.height) + " pixels (1 to 4096 each)");
    }
    const demogen::CameraModel model(camera);
    demogen::Image image;
    image.width = camera.width;
    image.height = camera.height;
    image.channels = 3;
    image.pixels.resize(static_cast<size_t>(image.width) * image.height * 3);
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x) {
        uint8_t* p = &image.pixels[(static_cast<size_t>(y) * image.width + x) * 3];
        p[0] = static_cast<uint8_t>(50 + 70 * y / image.height);
        p[1] = static_cast<uint8_t>(60 + 50 * y / image.height);
        p[2] = 80;
      }
    }
    auto disc = [&](const demogen::Vec3& at, double radius_m, uint8_t r, uint8_t g, uint8_t b) {
      const demogen::Projection p = model.Project(at);
      if (!p.in_front) return;
      const double radius = std::max(1.0, radius_m * model.PixelsPerMetre(p.depth));
      for (int y = std::max(0, static_cast<int>(p.v - radius)); y <= std::min(image.height - 1, static_cast<int>(p.v + radius)); ++y) {
        for (int x = std::max(0, static_cast<int>(p.u - radius)); x <= std::min(image.width - 1, static_cast<int>(p.u + radius)); ++x) {
          if (std::hypot(x + 0.5 - p.u, y + 0.5 - p.v) > radius) continue;
          uint8_t* px = &image.pixels[(static_cast<size_t>(y) * image.width + x) * 3];
          px[0] = r;
          px[1] = g;
          px[2] = b;
        }
      }
    };
    for (const auto& pose : poses_) disc(pose.pos, 0.012, 120, 200, 255);
    for (const auto& site : world_.sites) {
      if (site.visible) {
        disc(SitePosition(site), site.radius, static_cast<uint8_t>(255 * site.rgba[0]),
             static_cast<uint8_t>(255 * site.rgba[1]), static_cast<uint8_t>(255 * site.rgba[2]));
      }
    }
    const uint8_t shade = static_cast<uint8_t>(150 + 100 * openness_);
    disc(hand_, 0.025, 250, shade, shade);
    return image;
  }

  // the whole episode state: hand, fingers, time, and the layout-applied scene (body positions,
  // joint values, site positions), so a state restores into any episode of the same scene
  demogen::Expected<demogen::SimState> SaveState() const override {
    if (!running_) return demogen::FailedPreconditionError("SaveState before Reset");
    std::vector<double> v = {time_, hand_[0], hand_[1], hand_[2], mocap_[0], mocap_[1], mocap_[2], openness_, grip_};
    for (const auto& body : world_.bodies) {
      v.insert(v.end(), body.pose.pos.begin(), body.pose.pos.end());
      for (const auto& joint : body.joints) v.push_back(joint.initial);
    }
    for (const auto& site : world_.sites) v.insert(v.end(), site.pos.begin(), site.pos.end());
    return demogen::SimState{kBackend, std::move(v)};
  }

  demogen::Status RestoreState(const demogen::SimState& state) override {
    if (!built_) return demogen::FailedPreconditionError("RestoreState before Build");
    if (state.backend != kBackend) {
      return demogen::InvalidArgumentError("a state saved by '" + state.backend + "', not by " + kBackend);
    }
    size_t expected = 9 + 3 * scene_.sites.size();
    for (const auto& body : scene_.bodies) expected += 3 + body.joints.size();
    if (state.values.size() != expected) {
      return demogen::InvalidArgumentError("a state of " + std::to_string(state.values.size()) + " values; this scene's has " +
                                           std::to_string(expected) + " (a state of another scene)");
    }
    const auto& v = state.values;
    time_ = v[0];
    hand_ = {v[1], v[2], v[3]};
    mocap_ = {v[4], v[5], v[6]};
    openness_ = v[7];
    grip_ = v[8];
    world_ = scene_;
    size_t at = 9;
    for (auto& body : world_.bodies) {
      body.pose.pos = {v[at], v[at + 1], v[at + 2]};
      at += 3;
      for (auto& joint : body.joints) joint.initial = v[at++];
    }
    for (auto& site : world_.sites) {
      site.pos = {v[at], v[at + 1], v[at + 2]};
      at += 3;
    }
    poses_ = demogen::WorldPoses(world_);
    running_ = true;
    return demogen::OkStatus();
  }

 private:
  demogen::Vec3 Clip(const demogen::Vec3& p) const {
    demogen::Vec3 out;
    for (int k = 0; k < 3; ++k) out[k] = std::clamp(p[k], scene_.gripper.mocap_low[k], scene_.gripper.mocap_high[k]);
    return out;
  }

  demogen::Vec3 SitePosition(const demogen::Site& site) const {
    const int body = site.body.empty() ? -1 : demogen::FindBody(world_, site.body);
    return body < 0 ? site.pos : demogen::Transform(poses_[static_cast<size_t>(body)], site.pos);
  }

  KinematicConfig config_;
  demogen::Scene scene_, world_;
  std::vector<demogen::Pose> poses_;
  demogen::Vec3 hand_{0, 0.6, 0.2}, mocap_{0, 0.6, 0.2};
  double openness_ = 1.0, grip_ = -1.0, time_ = 0;
  bool built_ = false, running_ = false;
};

}  // namespace acme

DEMOGEN_PLUGIN(acme::KinematicSim, demogen::Simulator, acme::KinematicConfig, "acme.kinematic-sim", "1.0.0",
               "A kinematic backend: the hand follows the mocap, nothing else moves (a template)",
               DEMOGEN_PLUGIN_FLAG_DETERMINISTIC);
DEMOGEN_PLUGIN_LIBRARY();
