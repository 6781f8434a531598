// acme.sketch-generator: a kinematic sketch of a motion plan. The hand follows the plan as
// demogen/plan.h executes it, without physics; every frame draws the scene's sites and body
// origins as dots and the hand as a disc, through the request's camera.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "demogen/camera_model.h"
#include "demogen/kinematics.h"
#include "demogen/plan.h"
#include "demogen/plugin.h"
#include "demogen/video_generator.h"

namespace acme {

struct SketchConfig {
  double hand_radius = 0.025;
  double fps = 80.0 / 3.0;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(DEMOGEN_NVP(hand_radius), "radius of the drawn hand (m)", demogen::Range{0.001, 0.2});
    a->Visit(DEMOGEN_NVP(fps), "frame rate written into the video", demogen::Range{1.0, 1000.0});
  }
};

class SketchGenerator final : public demogen::VideoGenerator {
 public:
  SketchGenerator(demogen::HostContext&, SketchConfig config) : config_(config) {}

  demogen::Expected<demogen::GeneratedDemo> Generate(const demogen::GenerateRequest& request) override {
    if (request.plan.steps.empty()) return demogen::InvalidArgumentError("the plan has no steps");
    if (request.camera.width <= 0 || request.camera.height <= 0) {
      return demogen::InvalidArgumentError("a camera of " + std::to_string(request.camera.width) + "x" +
                                           std::to_string(request.camera.height) + " pixels");
    }
    const demogen::Scene scene = demogen::ApplyLayout(request.scene, request.layout);
    const std::vector<demogen::Pose> poses = demogen::WorldPoses(scene);
    std::vector<demogen::Vec3> points;  // what is drawn of the scene: sites, then body origins
    for (const auto& site : scene.sites) points.push_back(SitePosition(scene, poses, site));
    for (const auto& pose : poses) points.push_back(pose.pos);

    const demogen::CameraModel camera(request.camera);
    demogen::Vec3 hand = request.layout.mocap;
    double grip = -1;
    int control_step = 0;
    demogen::GeneratedDemo demo;
    demo.video.fps = config_.fps;
    demo.video.camera = request.camera;
    std::ostringstream steps;
    auto frame = [&] { demo.video.frames.push_back(Draw(camera, points, hand, grip)); };
    frame();
    for (size_t i = 0; i < request.plan.steps.size(); ++i) {
      const demogen::PlanStep& step = request.plan.steps[i];
      const demogen::PlanPrimitive* primitive = demogen::FindPlanPrimitive(step.primitive);
      if (primitive == nullptr) {
        return demogen::InvalidArgumentError("plan step " + std::to_string(i) + ": unknown primitive '" + step.primitive +
                                             "'; known: " + demogen::PlanPrimitiveNames());
      }
      auto target = Target(scene, poses, step);
      if (!target.ok()) return target.status().WithPrefix("plan step " + std::to_string(i));
      grip = std::clamp(step.gripper, -1.0, 1.0);
      int taken = 0;
      bool reached = false;
      for (; taken < step.max_steps; ++taken) {
        if (primitive->motion == demogen::PlanMotion::kTrack &&
            demogen::Norm(demogen::Sub(*target, hand)) < step.tolerance) {
          reached = true;
          break;
        }
        if (primitive->motion == demogen::PlanMotion::kTrack) {
          for (int k = 0; k < 3; ++k) hand[k] += 0.01 * std::clamp(step.gain * ((*target)[k] - hand[k]), -1.0, 1.0);
        }
        if (++control_step % std::max(1, request.frame_skip) == 0 &&
            static_cast<int>(demo.video.frames.size()) < std::max(2, request.max_frames)) {
          frame();
        }
      }
      steps << (i ? ", " : "") << "{\"index\": " << i << ", \"primitive\": \"" << step.primitive
            << "\", \"control_steps\": " << taken << ", \"status\": \""
            << (primitive->motion == demogen::PlanMotion::kHold || reached ? "completed" : "timed_out") << "\"}";
    }
    if (demo.video.frames.size() < 2) frame();  // at least one transition
    demo.metadata_json = "{\"generator\": \"acme.sketch-generator\", \"control_steps\": " +
                         std::to_string(control_step) + ", \"plan_steps\": [" + steps.str() + "]}";
    return demo;
  }

 private:
  static demogen::Vec3 SitePosition(const demogen::Scene& scene, const std::vector<demogen::Pose>& poses,
                                    const demogen::Site& site) {
    const int body = site.body.empty() ? -1 : demogen::FindBody(scene, site.body);
    return body < 0 ? site.pos : demogen::Transform(poses[static_cast<size_t>(body)], site.pos);
  }

  // the step's target: its entity's world position (a site, else a body origin) plus its offset
  static demogen::Expected<demogen::Vec3> Target(const demogen::Scene& scene, const std::vector<demogen::Pose>& poses,
                                                 const demogen::PlanStep& step) {
    if (step.entity.empty()) return step.offset;
    const int site = demogen::FindSite(scene, step.entity);
    if (site >= 0) return demogen::Add(SitePosition(scene, poses, scene.sites[static_cast<size_t>(site)]), step.offset);
    const int body = demogen::FindBody(scene, step.entity);
    if (body >= 0) return demogen::Add(poses[static_cast<size_t>(body)].pos, step.offset);
    return demogen::InvalidArgumentError("no site or body named '" + step.entity + "' in the scene");
  }

  demogen::Image Draw(const demogen::CameraModel& camera, const std::vector<demogen::Vec3>& points,
                      const demogen::Vec3& hand, double grip) const {
    demogen::Image image;
    image.width = camera.width();
    image.height = camera.height();
    image.channels = 3;
    image.pixels.resize(static_cast<size_t>(image.width) * image.height * 3);
    for (int y = 0; y < image.height; ++y) {  // a floor-like gradient
      for (int x = 0; x < image.width; ++x) {
        uint8_t* p = &image.pixels[(static_cast<size_t>(y) * image.width + x) * 3];
        p[0] = static_cast<uint8_t>(40 + 60 * y / std::max(1, image.height));
        p[1] = static_cast<uint8_t>(50 + 40 * y / std::max(1, image.height));
        p[2] = 70;
      }
    }
    auto disc = [&](const demogen::Vec3& at, double radius_m, const uint8_t (&rgb)[3]) {
      const demogen::Projection p = camera.Project(at);
      if (!p.in_front) return;
      const double r = std::max(1.0, radius_m * camera.PixelsPerMetre(p.depth));
      for (int y = std::max(0, static_cast<int>(p.v - r)); y <= std::min(image.height - 1, static_cast<int>(p.v + r)); ++y) {
        for (int x = std::max(0, static_cast<int>(p.u - r)); x <= std::min(image.width - 1, static_cast<int>(p.u + r)); ++x) {
          if (std::hypot(x + 0.5 - p.u, y + 0.5 - p.v) > r) continue;
          uint8_t* px = &image.pixels[(static_cast<size_t>(y) * image.width + x) * 3];
          for (int c = 0; c < 3; ++c) px[c] = rgb[c];
        }
      }
    };
    static constexpr uint8_t kPoint[3] = {120, 200, 255};
    static constexpr uint8_t kOpen[3] = {250, 250, 250};
    static constexpr uint8_t kClosed[3] = {255, 150, 40};
    for (const auto& p : points) disc(p, 0.01, kPoint);
    disc(hand, config_.hand_radius, grip > 0 ? kClosed : kOpen);
    return image;
  }

  SketchConfig config_;
};

}  // namespace acme

DEMOGEN_PLUGIN(acme::SketchGenerator, demogen::VideoGenerator, acme::SketchConfig, "acme.sketch-generator", "1.0.0",
               "A kinematic sketch of the plan: sites, bodies and the hand, no physics (a template)",
               DEMOGEN_PLUGIN_FLAG_DETERMINISTIC);
DEMOGEN_PLUGIN_LIBRARY();
