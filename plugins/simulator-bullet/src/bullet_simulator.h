// bullet_simulator.h: the Bullet 3 backend of the Simulator kind.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <btBulletDynamicsCommon.h>

#include "bullet_config.h"
#include "demogen/host_context.h"
#include "demogen/scene.h"
#include "demogen/simulator.h"
#include "hand_drive.h"
#include "scene_renderer.h"

namespace demogen::bullet {

/// Contact material of one rigid body, read by the contact callback through the body's user
/// pointer: friction per compound child, and an optional spring-damper contact.
struct Material {
  std::vector<double> friction;
  double contact_stiffness = 0;  // N/m; 0 = rigid
  double contact_damping = 0;    // N s/m
};

/// Simulates a demogen::Scene with Bullet's btDiscreteDynamicsWorld (double precision).
///
/// Every Scene body becomes a btRigidBody: static when it has no joints and hangs off the
/// world or a static body, merged into its parent's compound when it is welded to a moving
/// body, and otherwise dynamic. A hinge, or one to three orthogonal slides, become one
/// btGeneric6DofSpring2Constraint to the parent; joint damping is applied implicitly and
/// springs explicitly, as MuJoCo integrates them. The common gripper is a floating hand with
/// a fixed orientation, pulled toward the mocap target by a calibrated drive (hand_drive.h),
/// and two fingers on slides with MuJoCo-like position servos on soft pads. Frames are drawn
/// by the MuJoCo backend's renderer from the simulated poses (scene_renderer.h).
///
/// Not copyable or movable (Bullet objects point at each other). One thread at a time.
class BulletSimulator final : public Simulator {
 public:
  /// A simulator with nothing built yet. InvalidArgument when `config` is inconsistent (the
  /// host has already checked types and ranges).
  static Expected<std::unique_ptr<BulletSimulator>> Create(HostContext& host, BulletConfig config);
  ~BulletSimulator() override;

  Status Build(const Scene& scene) override;
  Status Reset(const Layout& layout) override;
  Status Step(const Control& control) override;
  Expected<Readout> Read() const override;
  Expected<Image> Render(const Camera& camera) override;
  Expected<SimState> SaveState() const override;
  Status RestoreState(const SimState& state) override;

 private:
  // one Bullet rigid body and its shapes
  struct Rigid {
    std::unique_ptr<btCompoundShape> shape;
    std::vector<std::unique_ptr<btCollisionShape>> children;
    Material material;
    std::unique_ptr<btRigidBody> body;
    btTransform com_in_root;  // centre-of-mass frame in the frame of its root body
    int root = -1;            // Scene body owning it; -1 for gripper parts
    bool dynamic = false;
    double mass = 0;
    int group = 0;
    int mask = 0;
  };
  // where a Scene body lives
  struct BodyLink {
    int rigid = -1;
    btTransform in_root;  // body frame in its rigid's root body frame (identity for roots)
    int joint_block = -1;
    bool free = false;
  };
  // the joints of one body as one constraint to its parent
  struct JointBlock {
    int body = -1;
    int parent_rigid = -1;  // -1: the world
    int rigid = -1;
    bool hinge = false;
    int axes = 0;                   // 1 for a hinge, 1-3 for slides
    std::vector<int> joints;        // indices into the body's joints, frame axis order
    btTransform frame_in_body;      // joint frame in the body frame (x = first axis)
    std::unique_ptr<btGeneric6DofSpring2Constraint> constraint;
  };

  BulletSimulator(HostContext& host, BulletConfig config);

  Status BuildRigids();
  Status BuildGripper();
  Status BuildJoints();
  void DestroyWorld();

  btTransform ParentWorld(int body, const std::vector<btTransform>& world) const;
  btTransform RigidWorldOfRoot(int rigid, const btTransform& root_world) const;
  void PlaceBodies(const std::vector<std::vector<double>>& joint_values);
  void UpdateJointFrames();
  void PlaceGripper(const btVector3& hand);
  void DropContactCaches() const;
  void Substep();
  void ApplyJointForces(double dt);
  void ApplyFingerServo(int finger, double q, double v, double ctrl) const;
  double JointValue(const JointBlock& block, int axis) const;
  double JointVelocity(const JointBlock& block, int axis, btVector3* world_axis,
                       btVector3* world_point) const;
  btTransform BodyWorld(int body) const;
  btVector3 HandPosition() const;
  double FingerPosition(int finger) const;

  HostContext* host_;
  BulletConfig config_;
  Scene scene_;
  std::vector<int> parent_;     // each body's parent index, -1 for the world
  std::vector<int> site_body_;  // each site's body index, -1 for the world
  bool built_ = false;
  bool reset_ = false;

  // bullet world
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver_;
  std::unique_ptr<btDiscreteDynamicsWorld> world_;
  std::unique_ptr<btRigidBody> world_anchor_;
  std::vector<std::unique_ptr<Rigid>> rigids_;
  std::vector<BodyLink> links_;
  std::vector<JointBlock> blocks_;

  // per-episode placement
  std::vector<Pose> zero_poses_;  // each body's pose in its parent at joint zero
  std::vector<Vec3> site_pos_;    // each site's position in its body

  // gripper
  int hand_rigid_ = -1;
  int finger_rigid_[2] = {-1, -1};  // right, left
  // per finger: the servo (slide with a velocity motor) and its range (a limit-only slide);
  // Spring2 switches a motor off at its own limits when it drives a linear axis, so the two
  // live in separate constraints
  std::unique_ptr<btGeneric6DofSpring2Constraint> finger_joint_[2];
  std::unique_ptr<btGeneric6DofSpring2Constraint> finger_limit_[2];
  double gripper_mass_ = 0;
  HandDrive drive_;
  btVector3 rest_offset_{0, 0, 0};

  // control state
  Vec3 mocap_{0, 0, 0};
  double grip_ = -1;
  double time_ = 0;

  std::unique_ptr<SceneRenderer> renderer_;
};

}  // namespace demogen::bullet
