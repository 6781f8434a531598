// bullet_simulator.cc: Scene -> Bullet world, stepping, readout and state snapshots.
#include "bullet_simulator.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include <BulletCollision/CollisionDispatch/btCollisionObjectWrapper.h>
#include <BulletCollision/CollisionDispatch/btManifoldResult.h>

namespace demogen::bullet {
namespace {

constexpr char kBackend[] = "bullet";
constexpr double kStateVersion = 1;
constexpr int kGripperGroup = 1 << 6;
constexpr int kNoCollisionGroup = 1 << 7;

btVector3 ToBt(const Vec3& v) { return btVector3(v[0], v[1], v[2]); }
Vec3 FromBt(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
btQuaternion ToBt(const Quat& q) { return btQuaternion(q[1], q[2], q[3], q[0]); }
Quat FromBt(const btQuaternion& q) { return {q.w(), q.x(), q.y(), q.z()}; }
btTransform ToBt(const Pose& p) {
  btQuaternion q = ToBt(p.quat);
  if (q.length2() < 1e-12) q = btQuaternion::getIdentity();
  return btTransform(q.normalized(), ToBt(p.pos));
}
Pose FromBt(const btTransform& t) { return {FromBt(t.getOrigin()), FromBt(t.getRotation())}; }

const Material* MaterialOf(const btCollisionObjectWrapper* wrap) {
  return static_cast<const Material*>(wrap->getCollisionObject()->getUserPointer());
}

double ChildFriction(const btCollisionObjectWrapper* wrap, int index) {
  const Material* m = MaterialOf(wrap);
  if (m == nullptr || m->friction.empty()) return wrap->getCollisionObject()->getFriction();
  if (index < 0 || index >= static_cast<int>(m->friction.size())) return m->friction[0];
  return m->friction[index];
}

// max-combined friction per geom, as MuJoCo combines it (Bullet multiplies by default)
bool CombineMaterials(btManifoldPoint& cp, const btCollisionObjectWrapper* wrap0, int, int index0,
                      const btCollisionObjectWrapper* wrap1, int, int index1) {
  cp.m_combinedFriction = std::max(ChildFriction(wrap0, index0), ChildFriction(wrap1, index1));
  cp.m_combinedRestitution = 0;
  // the finger pads are soft, as MuJoCo's pad contacts: a finger that backs off by a tenth
  // of a millimetre keeps most of its squeeze instead of letting go
  for (const Material* m : {MaterialOf(wrap0), MaterialOf(wrap1)}) {
    if (m != nullptr && m->contact_stiffness > 0) {
      cp.m_contactPointFlags |= BT_CONTACT_FLAG_CONTACT_STIFFNESS_DAMPING;
      cp.m_combinedContactStiffness1 = m->contact_stiffness;
      cp.m_combinedContactDamping1 = m->contact_damping;
    }
  }
  return true;
}

// a primitive's volume and its inertia per unit mass about its centre, in its own axes
struct GeomMass {
  double volume = 0;
  btVector3 unit_inertia{0, 0, 0};
};

GeomMass MassOf(const Geom& g) {
  const double pi = M_PI;
  GeomMass out;
  switch (g.type) {
    case GeomType::kBox: {
      double a = g.size[0], b = g.size[1], c = g.size[2];
      out.volume = 8 * a * b * c;
      out.unit_inertia = btVector3((b * b + c * c) / 3, (a * a + c * c) / 3, (a * a + b * b) / 3);
      break;
    }
    case GeomType::kSphere: {
      double r = g.size[0];
      out.volume = 4.0 / 3.0 * pi * r * r * r;
      double i = 0.4 * r * r;
      out.unit_inertia = btVector3(i, i, i);
      break;
    }
    case GeomType::kCylinder: {
      double r = g.size[0], h = g.size[1];
      out.volume = pi * r * r * 2 * h;
      double ix = (3 * r * r + 4 * h * h) / 12;
      out.unit_inertia = btVector3(ix, ix, r * r / 2);
      break;
    }
    case GeomType::kCapsule: {
      double r = g.size[0], h = g.size[1];
      double vc = pi * r * r * 2 * h, vs = 4.0 / 3.0 * pi * r * r * r;
      out.volume = vc + vs;
      double l = 2 * h;
      double ix = (vc * (3 * r * r + l * l) / 12 + vs * (0.4 * r * r + l * l / 4 + 3 * l * r / 8)) /
                  out.volume;
      double iz = (vc * r * r / 2 + vs * 0.4 * r * r) / out.volume;
      out.unit_inertia = btVector3(ix, ix, iz);
      break;
    }
  }
  return out;
}

// mass, centre and inertia tensor (about the centre) in some common frame
struct MassProps {
  double mass = 0;
  btVector3 com{0, 0, 0};
  btMatrix3x3 inertia{0, 0, 0, 0, 0, 0, 0, 0, 0};
};

btMatrix3x3 Outer(const btVector3& d) {
  return btMatrix3x3(d.x() * d.x(), d.x() * d.y(), d.x() * d.z(), d.y() * d.x(), d.y() * d.y(),
                     d.y() * d.z(), d.z() * d.x(), d.z() * d.y(), d.z() * d.z());
}

btMatrix3x3 Scaled(const btMatrix3x3& m, double s) {
  return btMatrix3x3(m[0][0] * s, m[0][1] * s, m[0][2] * s, m[1][0] * s, m[1][1] * s, m[1][2] * s,
                     m[2][0] * s, m[2][1] * s, m[2][2] * s);
}

btMatrix3x3 Sum(const btMatrix3x3& a, const btMatrix3x3& b) {
  btMatrix3x3 out;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out[i][j] = a[i][j] + b[i][j];
  }
  return out;
}

// combines parts given with centres and tensors about their centres
MassProps Combine(const std::vector<MassProps>& parts) {
  MassProps out;
  for (const auto& p : parts) {
    out.mass += p.mass;
    out.com += p.com * p.mass;
  }
  if (out.mass <= 0) return out;
  out.com /= out.mass;
  for (const auto& p : parts) {
    btVector3 d = p.com - out.com;
    btMatrix3x3 shift = Sum(Scaled(btMatrix3x3::getIdentity(), d.length2()), Scaled(Outer(d), -1));
    out.inertia = Sum(out.inertia, Sum(p.inertia, Scaled(shift, p.mass)));
  }
  return out;
}

// mass properties of one Scene body in its own frame
MassProps BodyMass(const Body& body) {
  std::vector<MassProps> parts;
  auto add_geoms = [&](bool colliding_only) {
    for (const auto& g : body.geoms) {
      if (colliding_only && !g.collide) continue;
      GeomMass gm = MassOf(g);
      MassProps p;
      p.mass = gm.volume * g.density;
      if (p.mass <= 0) continue;
      btTransform t = ToBt(g.pose);
      p.com = t.getOrigin();
      btMatrix3x3 local(gm.unit_inertia.x() * p.mass, 0, 0, 0, gm.unit_inertia.y() * p.mass, 0, 0, 0,
                        gm.unit_inertia.z() * p.mass);
      p.inertia = t.getBasis() * local * t.getBasis().transpose();
      parts.push_back(p);
    }
  };
  add_geoms(true);
  if (parts.empty()) add_geoms(false);
  MassProps out = Combine(parts);
  if (body.mass > 0) {
    if (out.mass > 0) {
      out.inertia = Scaled(out.inertia, body.mass / out.mass);
    } else {
      double i = body.mass * 1e-4;
      out.inertia = btMatrix3x3(i, 0, 0, 0, i, 0, 0, 0, i);
    }
    out.mass = body.mass;
  }
  if (body.inertia[0] > 0 || body.inertia[1] > 0 || body.inertia[2] > 0) {
    out.inertia = btMatrix3x3(body.inertia[0], 0, 0, 0, body.inertia[1], 0, 0, 0, body.inertia[2]);
  }
  if (out.mass <= 0) {
    out.mass = 1e-3;
    out.inertia = btMatrix3x3(1e-7, 0, 0, 0, 1e-7, 0, 0, 0, 1e-7);
  }
  return out;
}

std::unique_ptr<btCollisionShape> MakeShape(const Geom& g, double margin) {
  std::unique_ptr<btCollisionShape> shape;
  switch (g.type) {
    case GeomType::kBox:
      shape = std::make_unique<btBoxShape>(ToBt(g.size));
      break;
    case GeomType::kSphere:
      shape = std::make_unique<btSphereShape>(g.size[0]);
      break;
    case GeomType::kCylinder:
      shape = std::make_unique<btCylinderShapeZ>(btVector3(g.size[0], g.size[0], g.size[1]));
      break;
    case GeomType::kCapsule:
      shape = std::make_unique<btCapsuleShapeZ>(g.size[0], 2 * g.size[1]);
      break;
  }
  if (g.type == GeomType::kBox || g.type == GeomType::kCylinder) shape->setMargin(margin);
  return shape;
}

Status CheckGeom(const Body& body, const Geom& g) {
  auto name = "geom '" + g.name + "' of body '" + body.name + "'";
  if (!IsFinite(g.size) || !IsFinite(g.pose.pos)) {
    return InvalidArgumentError(name + " has a non-finite size or position");
  }
  int needed = g.type == GeomType::kBox ? 3 : g.type == GeomType::kSphere ? 1 : 2;
  for (int i = 0; i < needed; ++i) {
    if (g.size[i] <= 0) {
      return InvalidArgumentError(name + " has a non-positive size component " + std::to_string(i) +
                                  "; give half extents (box), {r} (sphere) or {r, half length}");
    }
  }
  if (g.friction < 0 || g.density < 0) {
    return InvalidArgumentError(name + " has a negative friction or density");
  }
  return OkStatus();
}

// an orthonormal basis whose x axis is `x`
btMatrix3x3 BasisWithX(const btVector3& x) {
  btVector3 y, z;
  btPlaneSpace1(x, y, z);
  return btMatrix3x3(x.x(), y.x(), z.x(), x.y(), y.y(), z.y(), x.z(), y.z(), z.z());
}

}  // namespace

Expected<std::unique_ptr<BulletSimulator>> BulletSimulator::Create(HostContext& host,
                                                                   BulletConfig config) {
  if (config.hand_rest_offset.size() != 3) {
    return InvalidArgumentError("hand_rest_offset must hold 3 numbers (x, y, z), got " +
                                std::to_string(config.hand_rest_offset.size()));
  }
  return std::unique_ptr<BulletSimulator>(new BulletSimulator(host, std::move(config)));
}

BulletSimulator::BulletSimulator(HostContext& host, BulletConfig config)
    : host_(&host), config_(std::move(config)) {
  rest_offset_ = btVector3(config_.hand_rest_offset[0], config_.hand_rest_offset[1],
                           config_.hand_rest_offset[2]);
}

BulletSimulator::~BulletSimulator() { DestroyWorld(); }

void BulletSimulator::DestroyWorld() {
  if (world_) {
    for (auto& block : blocks_) {
      if (block.constraint) world_->removeConstraint(block.constraint.get());
    }
    for (int f = 0; f < 2; ++f) {
      if (finger_joint_[f]) world_->removeConstraint(finger_joint_[f].get());
      if (finger_limit_[f]) world_->removeConstraint(finger_limit_[f].get());
    }
    for (auto& rigid : rigids_) world_->removeRigidBody(rigid->body.get());
  }
  blocks_.clear();
  for (int f = 0; f < 2; ++f) {
    finger_joint_[f].reset();
    finger_limit_[f].reset();
  }
  rigids_.clear();
  links_.clear();
  world_.reset();
  solver_.reset();
  broadphase_.reset();
  dispatcher_.reset();
  collision_config_.reset();
  world_anchor_.reset();
  renderer_.reset();
  built_ = false;
  reset_ = false;
}

Status BulletSimulator::Build(const Scene& scene) {
  DestroyWorld();
  // validate the scene before touching Bullet
  if (!(scene.physics.timestep > 0) || !std::isfinite(scene.physics.timestep)) {
    return InvalidArgumentError("physics.timestep must be positive, got " +
                                std::to_string(scene.physics.timestep));
  }
  if (scene.physics.substeps < 1) {
    return InvalidArgumentError("physics.substeps must be at least 1, got " +
                                std::to_string(scene.physics.substeps));
  }
  std::map<std::string, int> names;
  for (size_t i = 0; i < scene.bodies.size(); ++i) {
    const Body& b = scene.bodies[i];
    if (b.name.empty()) return InvalidArgumentError("body " + std::to_string(i) + " has no name");
    if (names.count(b.name)) return InvalidArgumentError("body '" + b.name + "' is defined twice");
    if (!b.parent.empty() && !names.count(b.parent)) {
      return InvalidArgumentError("body '" + b.name + "' names parent '" + b.parent +
                                  "', which is not defined before it");
    }
    if (!IsFinite(b.pose.pos)) return InvalidArgumentError("body '" + b.name + "' has a non-finite pose");
    for (const auto& g : b.geoms) DEMOGEN_RETURN_IF_ERROR(CheckGeom(b, g));
    names[b.name] = static_cast<int>(i);
  }
  for (const auto& s : scene.sites) {
    if (!s.body.empty() && !names.count(s.body)) {
      return InvalidArgumentError("site '" + s.name + "' is attached to unknown body '" + s.body + "'");
    }
  }
  scene_ = scene;
  parent_.clear();
  for (const auto& b : scene.bodies) parent_.push_back(b.parent.empty() ? -1 : names[b.parent]);
  site_body_.clear();
  for (const auto& site : scene.sites) site_body_.push_back(site.body.empty() ? -1 : names[site.body]);

  // the world: double-precision Bullet, sequential impulses, no sleeping
  collision_config_ = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher_ = std::make_unique<btCollisionDispatcher>(collision_config_.get());
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  solver_ = std::make_unique<btSequentialImpulseConstraintSolver>();
  world_ = std::make_unique<btDiscreteDynamicsWorld>(dispatcher_.get(), broadphase_.get(),
                                                     solver_.get(), collision_config_.get());
  world_->setGravity(ToBt(scene.physics.gravity));
  auto& info = world_->getSolverInfo();
  info.m_numIterations = config_.solver_iterations;
  info.m_leastSquaresResidualThreshold = config_.solver_residual;
  info.m_splitImpulse = true;
  info.m_erp2 = config_.contact_erp;
  info.m_timeStep = scene.physics.timestep;
  // Bullet's contact callback is process-wide; it reads only each body's own Material, so
  // every simulator in the process can share it
  gContactAddedCallback = &CombineMaterials;
  world_anchor_ = std::make_unique<btRigidBody>(0, nullptr, nullptr);

  Status s = BuildRigids();
  if (s.ok()) s = BuildGripper();
  if (s.ok()) s = BuildJoints();
  if (!s.ok()) {
    DestroyWorld();
    return s;
  }
  zero_poses_.clear();
  for (const auto& b : scene_.bodies) zero_poses_.push_back(b.pose);
  site_pos_.clear();
  for (const auto& site : scene_.sites) site_pos_.push_back(site.pos);
  renderer_.reset();
  built_ = true;
  reset_ = false;
  return OkStatus();
}

Status BulletSimulator::BuildRigids() {
  const auto& bodies = scene_.bodies;
  links_.assign(bodies.size(), BodyLink{});
  std::map<std::string, int> index;
  for (size_t i = 0; i < bodies.size(); ++i) index[bodies[i].name] = static_cast<int>(i);

  // classify: static, dynamic root, or welded into a dynamic parent
  for (size_t i = 0; i < bodies.size(); ++i) {
    const Body& b = bodies[i];
    int parent = b.parent.empty() ? -1 : index[b.parent];
    bool parent_dynamic = parent >= 0 && rigids_[links_[parent].rigid]->dynamic;
    int frees = 0, hinges = 0, slides = 0;
    for (const auto& j : b.joints) {
      frees += j.type == JointType::kFree;
      hinges += j.type == JointType::kHinge;
      slides += j.type == JointType::kSlide;
    }
    if (frees > 0 && (b.joints.size() != 1 || parent >= 0)) {
      return InvalidArgumentError("body '" + b.name +
                                  "': a free joint must be the body's only joint and the body "
                                  "must hang off the world");
    }
    if (hinges > 1 || (hinges == 1 && slides > 0) || slides > 3) {
      return InvalidArgumentError("body '" + b.name +
                                  "': supported joint sets are one free joint, one hinge, or up "
                                  "to three orthogonal slides");
    }
    if (b.joints.empty() && parent_dynamic) {
      // welded to a moving body: its geoms join the parent's compound
      links_[i].rigid = links_[parent].rigid;
      links_[i].in_root = links_[parent].in_root * ToBt(b.pose);
      continue;
    }
    auto rigid = std::make_unique<Rigid>();
    rigid->root = static_cast<int>(i);
    rigid->dynamic = !b.joints.empty();
    links_[i].rigid = static_cast<int>(rigids_.size());
    links_[i].in_root = btTransform::getIdentity();
    links_[i].free = frees == 1;
    rigids_.push_back(std::move(rigid));
  }

  // shapes and mass properties per rigid
  for (size_t r = 0; r < rigids_.size(); ++r) {
    Rigid& rigid = *rigids_[r];
    std::vector<MassProps> parts;
    std::vector<std::pair<btTransform, const Geom*>> geoms;  // in the root frame
    for (size_t i = 0; i < bodies.size(); ++i) {
      if (links_[i].rigid != static_cast<int>(r)) continue;
      MassProps m = BodyMass(bodies[i]);
      const btTransform& t = links_[i].in_root;
      m.com = t * m.com;
      m.inertia = t.getBasis() * m.inertia * t.getBasis().transpose();
      parts.push_back(m);
      for (const auto& g : bodies[i].geoms) {
        if (g.collide) geoms.emplace_back(t * ToBt(g.pose), &g);
      }
    }
    btTransform com = btTransform::getIdentity();
    btVector3 principal(0, 0, 0);
    if (rigid.dynamic) {
      MassProps total = Combine(parts);
      btMatrix3x3 rot, diag = total.inertia;
      diag.diagonalize(rot, 1e-12, 32);
      principal = btVector3(std::max(diag[0][0], 1e-9), std::max(diag[1][1], 1e-9),
                            std::max(diag[2][2], 1e-9));
      if (rot.determinant() < 0) rot = Scaled(rot, -1);
      com = btTransform(rot, total.com);
      rigid.mass = total.mass;
    }
    rigid.com_in_root = com;
    rigid.shape = std::make_unique<btCompoundShape>(/*enableDynamicAabbTree=*/geoms.size() > 8);
    for (const auto& [t, g] : geoms) {
      rigid.children.push_back(MakeShape(*g, config_.collision_margin));
      rigid.shape->addChildShape(com.inverse() * t, rigid.children.back().get());
      rigid.material.friction.push_back(g->friction);
    }
    if (geoms.empty()) {
      // no contacts: a tiny sphere keeps Bullet's bookkeeping valid, filtered out below
      rigid.children.push_back(std::make_unique<btSphereShape>(1e-4));
      rigid.shape->addChildShape(btTransform::getIdentity(), rigid.children.back().get());
      rigid.material.friction.push_back(0);
    }
    double mass = rigid.dynamic ? rigid.mass : 0;
    btRigidBody::btRigidBodyConstructionInfo ci(mass, nullptr, rigid.shape.get(),
                                                rigid.dynamic ? principal : btVector3(0, 0, 0));
    ci.m_friction = *std::max_element(rigid.material.friction.begin(), rigid.material.friction.end());
    ci.m_restitution = 0;
    rigid.body = std::make_unique<btRigidBody>(ci);
    rigid.body->setUserPointer(&rigid.material);
    rigid.body->setCollisionFlags(rigid.body->getCollisionFlags() |
                                  btCollisionObject::CF_CUSTOM_MATERIAL_CALLBACK);
    rigid.body->setActivationState(DISABLE_DEACTIVATION);
    if (geoms.empty()) {
      rigid.group = kNoCollisionGroup;
      rigid.mask = 0;
    } else if (rigid.dynamic) {
      rigid.group = btBroadphaseProxy::DefaultFilter;
      rigid.mask = btBroadphaseProxy::AllFilter & ~kNoCollisionGroup;
    } else {
      rigid.group = btBroadphaseProxy::StaticFilter;
      rigid.mask = btBroadphaseProxy::AllFilter & ~btBroadphaseProxy::StaticFilter & ~kNoCollisionGroup;
    }
    world_->addRigidBody(rigid.body.get(), rigid.group, rigid.mask);
  }
  return OkStatus();
}

Status BulletSimulator::BuildGripper() {
  const Gripper& g = scene_.gripper;
  if (!(g.right_range >= 0) || !(g.left_range >= 0) || !(g.finger_kp > 0) ||
      !(g.weld_time_constant > 0) || !(g.pad_half[0] > 0 && g.pad_half[1] > 0 && g.pad_half[2] > 0)) {
    return InvalidArgumentError(
        "gripper: ranges must be non-negative and pad_half, finger_kp and weld_time_constant "
        "positive");
  }
  auto make = [&](double mass, std::vector<std::pair<btTransform, Geom>> geoms) {
    auto rigid = std::make_unique<Rigid>();
    rigid->dynamic = true;
    rigid->mass = mass;
    rigid->com_in_root = btTransform::getIdentity();
    rigid->shape = std::make_unique<btCompoundShape>(false);
    for (auto& [t, geom] : geoms) {
      rigid->children.push_back(MakeShape(geom, config_.collision_margin));
      rigid->shape->addChildShape(t, rigid->children.back().get());
      rigid->material.friction.push_back(geom.friction);
    }
    // no rotational dynamics: the hand's orientation is held fixed, fingers down
    btRigidBody::btRigidBodyConstructionInfo ci(mass, nullptr, rigid->shape.get(), btVector3(0, 0, 0));
    ci.m_friction = *std::max_element(rigid->material.friction.begin(), rigid->material.friction.end());
    ci.m_restitution = 0;
    rigid->body = std::make_unique<btRigidBody>(ci);
    rigid->body->setUserPointer(&rigid->material);
    rigid->body->setCollisionFlags(rigid->body->getCollisionFlags() |
                                   btCollisionObject::CF_CUSTOM_MATERIAL_CALLBACK);
    rigid->body->setActivationState(DISABLE_DEACTIVATION);
    rigid->body->setAngularFactor(0);
    rigid->body->setFlags(rigid->body->getFlags() | BT_DISABLE_WORLD_GRAVITY);
    rigid->body->setGravity(btVector3(0, 0, 0));
    rigid->group = kGripperGroup;
    rigid->mask = btBroadphaseProxy::AllFilter & ~kGripperGroup & ~kNoCollisionGroup;
    world_->addRigidBody(rigid->body.get(), rigid->group, rigid->mask);
    rigids_.push_back(std::move(rigid));
    return static_cast<int>(rigids_.size()) - 1;
  };

  // hand: the gripper base (spec §3.2 bounding box above the fingers)
  Geom base;
  base.type = GeomType::kBox;
  base.size = kHandBaseHalf;
  base.friction = 1.0;
  hand_rigid_ = make(config_.hand_mass, {{btTransform(btQuaternion::getIdentity(),
                                                      btVector3(kHandBaseCenter[0], kHandBaseCenter[1], kHandBaseCenter[2])),
                                          base}});
  // fingers: claw and pad, the pad 3 mm toward the centre, origins at the claw centres
  for (int f = 0; f < 2; ++f) {
    double side = f == 0 ? -1 : 1;  // right finger on the -y side
    Geom claw;
    claw.type = GeomType::kBox;
    claw.size = g.pad_half;
    claw.friction = 1.0;
    Geom pad = claw;
    pad.friction = g.pad_friction;
    finger_rigid_[f] = make(config_.finger_mass,
                            {{btTransform::getIdentity(), claw},
                             {btTransform(btQuaternion::getIdentity(), btVector3(0, -side * 0.003, 0)),
                              pad}});
  }
  for (int f = 0; f < 2; ++f) {
    rigids_[finger_rigid_[f]]->material.contact_stiffness = config_.pad_stiffness;
    rigids_[finger_rigid_[f]]->material.contact_damping = config_.pad_damping;
  }
  gripper_mass_ = config_.hand_mass + 2 * config_.finger_mass;

  // finger slides along world y relative to the hand: r_close [0, right], l_close [-left, 0]
  for (int f = 0; f < 2; ++f) {
    double side = f == 0 ? -1 : 1;
    btTransform in_hand(btQuaternion::getIdentity(), btVector3(0, side * g.finger_open, 0));
    auto& hand = *rigids_[hand_rigid_]->body;
    auto& finger = *rigids_[finger_rigid_[f]]->body;
    double lower = f == 0 ? 0 : -g.left_range, upper = f == 0 ? g.right_range : 0;
    finger_joint_[f] = std::make_unique<btGeneric6DofSpring2Constraint>(hand, finger, in_hand,
                                                                        btTransform::getIdentity());
    auto* c = finger_joint_[f].get();
    c->setLinearLowerLimit(btVector3(0, 1, 0));  // y free (lower > upper), x and z locked
    c->setLinearUpperLimit(btVector3(0, -1, 0));
    c->setAngularLowerLimit(btVector3(0, 0, 0));
    c->setAngularUpperLimit(btVector3(0, 0, 0));
    // a soft motor: its constraint force mixing makes the finger respond to contact forces
    // as a joint of inertia armature + damping * dt does in MuJoCo's implicit integration
    double m_eff = 1 / (1 / config_.finger_mass + 1 / config_.hand_mass);
    c->enableMotor(1, true);
    c->setMaxMotorForce(1, 1e6);
    c->setParam(BT_CONSTRAINT_CFM,
                m_eff / (config_.finger_armature + config_.finger_mass +
                         config_.finger_damping * scene_.physics.timestep),
                1);
    world_->addConstraint(c, /*disableCollisionsBetweenLinkedBodies=*/true);
    finger_limit_[f] = std::make_unique<btGeneric6DofSpring2Constraint>(hand, finger, in_hand,
                                                                        btTransform::getIdentity());
    auto* limit = finger_limit_[f].get();
    limit->setLinearLowerLimit(btVector3(1, lower, 1));
    limit->setLinearUpperLimit(btVector3(-1, upper, -1));
    limit->setAngularLowerLimit(btVector3(1, 1, 1));
    limit->setAngularUpperLimit(btVector3(-1, -1, -1));
    world_->addConstraint(limit, /*disableCollisionsBetweenLinkedBodies=*/true);
  }

  // the drive, calibrated against MetaWorld's arm at the task suite's weld time constant 0.03 s
  double w = config_.hand_frequency * 0.03 / g.weld_time_constant;
  HandDriveParams p;
  p.stiffness = w * w;
  p.damping = 2 * config_.hand_damping_ratio * w;
  p.arm_ratio = config_.arm_mass_ratio;
  p.arm_stiffness = config_.arm_frequency * config_.arm_frequency;
  p.arm_damping = config_.arm_damping;
  drive_ = HandDrive(p);
  return OkStatus();
}

Status BulletSimulator::BuildJoints() {
  const auto& bodies = scene_.bodies;
  std::map<std::string, int> index;
  for (size_t i = 0; i < bodies.size(); ++i) index[bodies[i].name] = static_cast<int>(i);
  std::map<std::string, int> joint_names;
  for (size_t i = 0; i < bodies.size(); ++i) {
    const Body& b = bodies[i];
    for (const auto& j : b.joints) {
      if (j.name.empty()) return InvalidArgumentError("body '" + b.name + "' has an unnamed joint");
      if (joint_names.count(j.name)) return InvalidArgumentError("joint '" + j.name + "' is defined twice");
      joint_names[j.name] = static_cast<int>(i);
      if (j.type != JointType::kFree) {
        btVector3 axis = ToBt(j.axis);
        if (!(axis.length() > 1e-9) || !IsFinite(j.axis) || !IsFinite(j.anchor)) {
          return InvalidArgumentError("joint '" + j.name + "' of body '" + b.name +
                                      "' needs a finite, non-zero axis and a finite anchor");
        }
        if (j.limited && !(j.lower <= j.upper)) {
          return InvalidArgumentError("joint '" + j.name + "' has lower limit " +
                                      std::to_string(j.lower) + " above upper limit " +
                                      std::to_string(j.upper));
        }
      }
    }
    if (b.joints.empty() || links_[i].free) continue;

    JointBlock block;
    block.body = static_cast<int>(i);
    block.rigid = links_[i].rigid;
    block.parent_rigid = b.parent.empty() ? -1 : links_[index[b.parent]].rigid;
    block.hinge = b.joints[0].type == JointType::kHinge;
    block.axes = static_cast<int>(b.joints.size());
    for (int k = 0; k < block.axes; ++k) block.joints.push_back(k);
    btMatrix3x3 basis;
    btVector3 origin(0, 0, 0);
    if (block.hinge) {
      // Spring2 measures its x angle left-handed (matrixToEulerXYZ), so the frame's x axis
      // points against the joint axis: its angle is then the joint's right-handed angle
      basis = BasisWithX(-ToBt(b.joints[0].axis).normalized());
      origin = ToBt(b.joints[0].anchor);
    } else {
      std::vector<btVector3> axes;
      for (const auto& j : b.joints) axes.push_back(ToBt(j.axis).normalized());
      for (size_t a = 0; a < axes.size(); ++a) {
        for (size_t c = 0; c < a; ++c) {
          if (std::fabs(axes[a].dot(axes[c])) > 1e-6) {
            return InvalidArgumentError("body '" + b.name + "': slide joints '" + b.joints[c].name +
                                        "' and '" + b.joints[a].name + "' must be orthogonal");
          }
        }
      }
      basis = BasisWithX(axes[0]);
      if (axes.size() >= 2) {
        btVector3 z = axes[0].cross(axes[1]);
        basis = btMatrix3x3(axes[0].x(), axes[1].x(), z.x(), axes[0].y(), axes[1].y(), z.y(),
                            axes[0].z(), axes[1].z(), z.z());
      }
      if (axes.size() == 3 && axes[0].cross(axes[1]).dot(axes[2]) < 0) {
        // a left-handed set: flip the third frame axis and read the third joint negated
        return InvalidArgumentError("body '" + b.name +
                                    "': three slide axes must form a right-handed set");
      }
    }
    block.frame_in_body = btTransform(basis, origin);

    btRigidBody& parent = block.parent_rigid < 0 ? *world_anchor_ : *rigids_[block.parent_rigid]->body;
    block.constraint = std::make_unique<btGeneric6DofSpring2Constraint>(
        parent, *rigids_[block.rigid]->body, btTransform::getIdentity(), btTransform::getIdentity());
    auto* c = block.constraint.get();
    btVector3 lin_lo(0, 0, 0), lin_hi(0, 0, 0), ang_lo(0, 0, 0), ang_hi(0, 0, 0);
    for (int k = 0; k < block.axes; ++k) {
      const Joint& j = b.joints[k];
      double lo = j.limited ? j.lower : 1, hi = j.limited ? j.upper : -1;  // lo > hi: free
      if (block.hinge) {
        ang_lo[0] = lo;
        ang_hi[0] = hi;
      } else {
        lin_lo[k] = lo;
        lin_hi[k] = hi;
      }
    }
    c->setLinearLowerLimit(lin_lo);
    c->setLinearUpperLimit(lin_hi);
    c->setAngularLowerLimit(ang_lo);
    c->setAngularUpperLimit(ang_hi);
    world_->addConstraint(c, /*disableCollisionsBetweenLinkedBodies=*/true);
    links_[i].joint_block = static_cast<int>(blocks_.size());
    blocks_.push_back(std::move(block));
  }
  return OkStatus();
}

btTransform BulletSimulator::ParentWorld(int body, const std::vector<btTransform>& world) const {
  int parent = parent_[body];
  return parent < 0 ? btTransform::getIdentity() : world[parent];
}

btTransform BulletSimulator::RigidWorldOfRoot(int rigid, const btTransform& root_world) const {
  return root_world * rigids_[rigid]->com_in_root;
}

btTransform BulletSimulator::BodyWorld(int body) const {
  const BodyLink& link = links_[body];
  const Rigid& rigid = *rigids_[link.rigid];
  return rigid.body->getWorldTransform() * rigid.com_in_root.inverse() * link.in_root;
}

void BulletSimulator::PlaceBodies(const std::vector<std::vector<double>>& joint_values) {
  const auto& bodies = scene_.bodies;
  std::vector<btTransform> world(bodies.size());
  for (size_t i = 0; i < bodies.size(); ++i) {
    btTransform parent = ParentWorld(static_cast<int>(i), world);
    btTransform zero = parent * ToBt(zero_poses_[i]);
    const BodyLink& link = links_[i];
    btTransform pose = zero;
    if (link.joint_block >= 0) {
      const JointBlock& block = blocks_[link.joint_block];
      btTransform motion = btTransform::getIdentity();
      if (block.hinge) {
        motion.setRotation(btQuaternion(btVector3(1, 0, 0), -joint_values[i][0]));
      } else {
        btVector3 d(0, 0, 0);
        for (int k = 0; k < block.axes; ++k) d[k] = joint_values[i][k];
        motion.setOrigin(d);
      }
      pose = zero * block.frame_in_body * motion * block.frame_in_body.inverse();
    }
    world[i] = pose;
    if (link.rigid >= 0 && rigids_[link.rigid]->root == static_cast<int>(i)) {
      Rigid& rigid = *rigids_[link.rigid];
      rigid.body->setCenterOfMassTransform(RigidWorldOfRoot(link.rigid, pose));
      rigid.body->setLinearVelocity(btVector3(0, 0, 0));
      rigid.body->setAngularVelocity(btVector3(0, 0, 0));
      rigid.body->setInterpolationLinearVelocity(btVector3(0, 0, 0));
      rigid.body->setInterpolationAngularVelocity(btVector3(0, 0, 0));
      rigid.body->clearForces();
    }
  }
}

void BulletSimulator::UpdateJointFrames() {
  // frames follow each body's zero pose, which a layout may move
  for (auto& block : blocks_) {
    btTransform zero_in_parent = ToBt(zero_poses_[block.body]);
    btTransform frame_a;
    if (block.parent_rigid < 0) {
      // the world anchor sits at the origin; compose the chain of static ancestors
      frame_a = zero_in_parent * block.frame_in_body;
    } else {
      int parent = parent_[block.body];
      const Rigid& pr = *rigids_[block.parent_rigid];
      frame_a = pr.com_in_root.inverse() * links_[parent].in_root * zero_in_parent * block.frame_in_body;
    }
    btTransform frame_b = rigids_[block.rigid]->com_in_root.inverse() * block.frame_in_body;
    block.constraint->setFrames(frame_a, frame_b);
  }
}

void BulletSimulator::PlaceGripper(const btVector3& hand) {
  const Gripper& g = scene_.gripper;
  auto place = [](btRigidBody* body, const btVector3& p) {
    body->setCenterOfMassTransform(btTransform(btQuaternion::getIdentity(), p));
    body->setLinearVelocity(btVector3(0, 0, 0));
    body->setAngularVelocity(btVector3(0, 0, 0));
    body->setInterpolationLinearVelocity(btVector3(0, 0, 0));
    body->setInterpolationAngularVelocity(btVector3(0, 0, 0));
    body->clearForces();
  };
  place(rigids_[hand_rigid_]->body.get(), hand);
  place(rigids_[finger_rigid_[0]]->body.get(), hand + btVector3(0, -g.finger_open, 0));
  place(rigids_[finger_rigid_[1]]->body.get(), hand + btVector3(0, g.finger_open, 0));
  drive_.Reset({hand.x(), hand.y(), hand.z()});
}

void BulletSimulator::DropContactCaches() const {
  // drop every proxy, pair and contact manifold, so the next step depends on the bodies'
  // state alone (Bullet's own recipe for reproducible runs: resetPool on an empty broadphase).
  // Only caches change, hence const: the simulated state is untouched
  for (auto it = rigids_.rbegin(); it != rigids_.rend(); ++it) world_->removeRigidBody((*it)->body.get());
  broadphase_->resetPool(dispatcher_.get());
  solver_->reset();
  for (auto& rigid : rigids_) world_->addRigidBody(rigid->body.get(), rigid->group, rigid->mask);
}

Status BulletSimulator::Reset(const Layout& layout) {
  if (!built_) return FailedPreconditionError("Reset called before Build");
  if (!IsFinite(layout.mocap)) return InvalidArgumentError("layout.mocap is not finite");
  std::map<std::string, int> body_index, site_index;
  std::map<std::string, std::pair<int, int>> joint_index;
  for (size_t i = 0; i < scene_.bodies.size(); ++i) {
    body_index[scene_.bodies[i].name] = static_cast<int>(i);
    for (size_t k = 0; k < scene_.bodies[i].joints.size(); ++k) {
      joint_index[scene_.bodies[i].joints[k].name] = {static_cast<int>(i), static_cast<int>(k)};
    }
  }
  for (size_t i = 0; i < scene_.sites.size(); ++i) site_index[scene_.sites[i].name] = static_cast<int>(i);

  // restore the scene's initial placement, then apply the layout
  std::vector<Pose> zero;
  for (const auto& b : scene_.bodies) zero.push_back(b.pose);
  std::vector<Vec3> sites;
  for (const auto& s : scene_.sites) sites.push_back(s.pos);
  std::vector<std::vector<double>> joints(scene_.bodies.size());
  for (size_t i = 0; i < scene_.bodies.size(); ++i) {
    for (const auto& j : scene_.bodies[i].joints) joints[i].push_back(j.initial);
  }
  for (const auto& [name, pos] : layout.body_positions) {
    auto it = body_index.find(name);
    if (it == body_index.end()) return NotFoundError("layout moves unknown body '" + name + "'");
    if (!IsFinite(pos)) return InvalidArgumentError("layout position of body '" + name + "' is not finite");
    const BodyLink& link = links_[it->second];
    if (rigids_[link.rigid]->root != it->second) {
      return InvalidArgumentError("layout moves body '" + name +
                                  "', which is welded to a moving parent; move the parent or give "
                                  "the body a joint");
    }
    zero[it->second].pos = pos;
  }
  for (const auto& [name, value] : layout.joint_positions) {
    auto it = joint_index.find(name);
    if (it == joint_index.end()) return NotFoundError("layout sets unknown joint '" + name + "'");
    if (!std::isfinite(value)) return InvalidArgumentError("layout value of joint '" + name + "' is not finite");
    auto [body, k] = it->second;
    if (scene_.bodies[body].joints[k].type == JointType::kFree) {
      return InvalidArgumentError("joint '" + name +
                                  "' is a free joint; place its body with layout.body_positions");
    }
    joints[body][k] = value;
  }
  for (const auto& [name, pos] : layout.site_positions) {
    auto it = site_index.find(name);
    if (it == site_index.end()) return NotFoundError("layout moves unknown site '" + name + "'");
    if (!IsFinite(pos)) return InvalidArgumentError("layout position of site '" + name + "' is not finite");
    sites[it->second] = pos;
  }
  zero_poses_ = std::move(zero);
  site_pos_ = std::move(sites);
  UpdateJointFrames();
  PlaceBodies(joints);

  // the hand starts at rest where it settles for this mocap target, the gripper open
  mocap_ = layout.mocap;
  grip_ = -1;
  PlaceGripper(ToBt(mocap_) + rest_offset_);
  DropContactCaches();
  reset_ = true;
  for (int s = 0; s < config_.settle_steps; ++s) {
    if (config_.history_free_steps) DropContactCaches();
    for (int k = 0; k < scene_.physics.substeps; ++k) Substep();
  }
  time_ = 0;
  return OkStatus();
}

Status BulletSimulator::Step(const Control& control) {
  if (!reset_) return FailedPreconditionError("Step called before Reset");
  if (!IsFinite(control.mocap) || !std::isfinite(control.grip)) {
    return InvalidArgumentError("control holds a non-finite value (mocap " +
                                std::to_string(control.mocap[0]) + ", " + std::to_string(control.mocap[1]) +
                                ", " + std::to_string(control.mocap[2]) +
                                "; grip " + std::to_string(control.grip) + ")");
  }
  // the mocap box of the scene and the actuator's control range, as MuJoCo clamps them
  const Gripper& g = scene_.gripper;
  for (int i = 0; i < 3; ++i) mocap_[i] = std::clamp(control.mocap[i], g.mocap_low[i], g.mocap_high[i]);
  grip_ = std::clamp(control.grip, -1.0, 1.0);
  if (config_.history_free_steps) DropContactCaches();
  for (int k = 0; k < scene_.physics.substeps; ++k) Substep();
  return OkStatus();
}

btVector3 BulletSimulator::HandPosition() const {
  return rigids_[hand_rigid_]->body->getWorldTransform().getOrigin();
}

double BulletSimulator::FingerPosition(int finger) const {
  double side = finger == 0 ? -1 : 1;
  return rigids_[finger_rigid_[finger]]->body->getWorldTransform().getOrigin().y() -
         HandPosition().y() - side * scene_.gripper.finger_open;
}

void BulletSimulator::ApplyFingerServo(int finger, double q, double v, double ctrl) const {
  // MuJoCo's position servo on an armature-dominated joint, integrated with implicit
  // damping in joint space: the soft slide motor targets the velocity the joint would reach
  // without contact, and never drives into the joint's range limits
  const Gripper& g = scene_.gripper;
  const double dt = scene_.physics.timestep;
  const double inertia = config_.finger_armature + config_.finger_mass;
  double force = g.finger_kp * (ctrl - q);
  double v_next = (inertia * v + dt * force) / (inertia + config_.finger_damping * dt);
  double lower = finger == 0 ? 0 : -g.left_range, upper = finger == 0 ? g.right_range : 0;
  v_next = std::clamp(v_next, std::min(0.0, (lower - q) / dt), std::max(0.0, (upper - q) / dt));
  finger_joint_[finger]->setTargetVelocity(1, -v_next);  // Spring2 counts linear motor velocity B to A
}

double BulletSimulator::JointValue(const JointBlock& block, int axis) const {
  const btRigidBody& a = block.parent_rigid < 0 ? *world_anchor_ : *rigids_[block.parent_rigid]->body;
  const btRigidBody& b = *rigids_[block.rigid]->body;
  btTransform fa = a.getWorldTransform() * block.constraint->getFrameOffsetA();
  btTransform fb = b.getWorldTransform() * block.constraint->getFrameOffsetB();
  btTransform rel = fa.inverse() * fb;
  if (block.hinge) {
    btQuaternion q = rel.getRotation();
    double angle = -2 * std::atan2(q.x(), q.w());  // the frame's x axis is -axis
    if (angle > M_PI) angle -= 2 * M_PI;
    if (angle < -M_PI) angle += 2 * M_PI;
    return angle;
  }
  return rel.getOrigin()[axis];
}

double BulletSimulator::JointVelocity(const JointBlock& block, int axis, btVector3* world_axis,
                                      btVector3* world_point) const {
  const btRigidBody* a = block.parent_rigid < 0 ? world_anchor_.get() : rigids_[block.parent_rigid]->body.get();
  const btRigidBody& b = *rigids_[block.rigid]->body;
  btTransform fb = b.getWorldTransform() * block.constraint->getFrameOffsetB();
  btTransform fa = a->getWorldTransform() * block.constraint->getFrameOffsetA();
  *world_axis = block.hinge ? -fa.getBasis().getColumn(0) : fa.getBasis().getColumn(axis);
  *world_point = fb.getOrigin();
  if (block.hinge) {
    return world_axis->dot(b.getAngularVelocity() - a->getAngularVelocity());
  }
  btVector3 va = a->getVelocityInLocalPoint(b.getCenterOfMassPosition() - a->getCenterOfMassPosition());
  return world_axis->dot(b.getLinearVelocity() - va);
}

void BulletSimulator::ApplyJointForces(double dt) {
  for (const auto& block : blocks_) {
    const Body& body = scene_.bodies[block.body];
    btRigidBody& b = *rigids_[block.rigid]->body;
    btRigidBody* a = block.parent_rigid < 0 ? nullptr : rigids_[block.parent_rigid]->body.get();
    bool a_moves = a != nullptr && a->getInvMass() > 0;
    for (int k = 0; k < block.axes; ++k) {
      const Joint& j = body.joints[k];
      if (j.damping <= 0 && j.stiffness <= 0) continue;
      btVector3 axis, point;
      double v = JointVelocity(block, k, &axis, &point);
      double q = JointValue(block, k);
      // the joint's effective inertia: about the hinge axis through the anchor, or the mass
      double inertia;
      if (block.hinge) {
        btVector3 r = b.getCenterOfMassPosition() - point;
        btVector3 perp = r - axis * r.dot(axis);
        btMatrix3x3 inv = b.getInvInertiaTensorWorld();
        double inv_i = axis.dot(inv * axis);
        inertia = (inv_i > 0 ? 1 / inv_i : 0) + (b.getInvMass() > 0 ? perp.length2() / b.getInvMass() : 0);
      } else {
        inertia = b.getInvMass() > 0 ? 1 / b.getInvMass() : 0;
      }
      if (inertia <= 0) continue;
      // implicit damping (unconditionally stable, like MuJoCo's Euler integrator) plus the
      // explicit spring toward spring_ref
      double spring = -j.stiffness * (q - j.spring_ref);
      double dv = dt * (spring - j.damping * v) / (inertia + j.armature + j.damping * dt);
      double impulse = inertia * dv;
      if (block.hinge) {
        b.applyTorqueImpulse(axis * impulse);
        if (a_moves) a->applyTorqueImpulse(-axis * impulse);
      } else {
        b.applyCentralImpulse(axis * impulse);
        if (a_moves) a->applyImpulse(-axis * impulse, b.getCenterOfMassPosition() - a->getCenterOfMassPosition());
      }
    }
  }
}

void BulletSimulator::Substep() {
  const double dt = scene_.physics.timestep;
  // hand drive toward the mocap target (plus the rest offset MuJoCo's arm load produces)
  btRigidBody& hand = *rigids_[hand_rigid_]->body;
  btVector3 x = hand.getWorldTransform().getOrigin();
  btVector3 v = hand.getLinearVelocity();
  btVector3 target = ToBt(mocap_) + rest_offset_;
  auto accel = drive_.HandAcceleration({target.x(), target.y(), target.z()}, {x.x(), x.y(), x.z()},
                                       {v.x(), v.y(), v.z()});
  hand.applyCentralForce(btVector3(accel[0], accel[1], accel[2]) * gripper_mass_);
  drive_.AdvanceArm({x.x(), x.y(), x.z()}, dt);

  // finger servos: ctrl = [grip, -grip]
  for (int f = 0; f < 2; ++f) {
    double q = FingerPosition(f);
    double vq = rigids_[finger_rigid_[f]]->body->getLinearVelocity().y() - v.y();
    ApplyFingerServo(f, q, vq, f == 0 ? grip_ : -grip_);
  }
  ApplyJointForces(dt);
  world_->stepSimulation(dt, 0, dt);
  time_ += dt;
}

Expected<Readout> BulletSimulator::Read() const {
  if (!reset_) return FailedPreconditionError("Read called before Reset");
  Readout out;
  out.time = time_;
  btVector3 hand = HandPosition();
  out.hand = FromBt(hand);
  double tip = scene_.gripper.tip_offset;
  out.right_tip = FromBt(rigids_[finger_rigid_[0]]->body->getWorldTransform().getOrigin() + btVector3(0, 0, -tip));
  out.left_tip = FromBt(rigids_[finger_rigid_[1]]->body->getWorldTransform().getOrigin() + btVector3(0, 0, -tip));
  std::vector<btTransform> world;
  for (size_t i = 0; i < scene_.bodies.size(); ++i) {
    world.push_back(BodyWorld(static_cast<int>(i)));
    out.bodies.push_back(FromBt(world.back()));
  }
  for (size_t s = 0; s < scene_.sites.size(); ++s) {
    btVector3 local = ToBt(site_pos_[s]);
    out.sites.push_back(FromBt(site_body_[s] < 0 ? local : world[site_body_[s]] * local));
  }
  for (size_t i = 0; i < scene_.bodies.size(); ++i) {
    const BodyLink& link = links_[i];
    if (link.free) {
      const btTransform& t = world[i];
      Quat q = FromBt(t.getRotation());
      out.joints.insert(out.joints.end(), {t.getOrigin().x(), t.getOrigin().y(), t.getOrigin().z(),
                                           q[0], q[1], q[2], q[3]});
    } else if (link.joint_block >= 0) {
      const JointBlock& block = blocks_[link.joint_block];
      for (int k = 0; k < block.axes; ++k) out.joints.push_back(JointValue(block, k));
    }
  }
  return out;
}

Expected<Image> BulletSimulator::Render(const Camera& camera) {
  if (!reset_) return FailedPreconditionError("Render called before Reset");
  if (camera.width <= 0 || camera.height <= 0 || camera.width > 4096 || camera.height > 4096) {
    return InvalidArgumentError("camera size " + std::to_string(camera.width) + "x" +
                                std::to_string(camera.height) + " is outside 1..4096");
  }
  if (!renderer_) {
    DEMOGEN_ASSIGN_OR_RETURN(renderer_, MakeSceneRenderer(scene_, host_->logger()));
  }
  DEMOGEN_ASSIGN_OR_RETURN(Readout r, Read());
  ScenePoses poses;
  poses.bodies = r.bodies;
  poses.hand = {r.hand, {1, 0, 0, 0}};
  poses.right_finger = FromBt(rigids_[finger_rigid_[0]]->body->getWorldTransform());
  poses.left_finger = FromBt(rigids_[finger_rigid_[1]]->body->getWorldTransform());
  poses.sites = r.sites;
  return renderer_->Render(poses, camera);
}

Expected<SimState> BulletSimulator::SaveState() const {
  if (!reset_) return FailedPreconditionError("SaveState called before Reset");
  // a restored world starts without contact caches; so does this one from here on, which
  // makes the two continue bit for bit alike
  if (!config_.history_free_steps) DropContactCaches();
  SimState s;
  s.backend = kBackend;
  auto& v = s.values;
  v = {kStateVersion, static_cast<double>(scene_.bodies.size()), static_cast<double>(scene_.sites.size()),
       static_cast<double>(rigids_.size()), time_, mocap_[0], mocap_[1], mocap_[2], grip_};
  for (double x : drive_.arm()) v.push_back(x);
  for (double x : drive_.arm_velocity()) v.push_back(x);
  for (const auto& p : zero_poses_) v.insert(v.end(), {p.pos[0], p.pos[1], p.pos[2], p.quat[0], p.quat[1], p.quat[2], p.quat[3]});
  for (const auto& p : site_pos_) v.insert(v.end(), {p[0], p[1], p[2]});
  for (const auto& rigid : rigids_) {
    // the basis matrix itself, not a quaternion, so a restore is bit-exact
    const btTransform& t = rigid->body->getWorldTransform();
    const btMatrix3x3& m = t.getBasis();
    btVector3 lin = rigid->body->getLinearVelocity(), ang = rigid->body->getAngularVelocity();
    v.insert(v.end(), {t.getOrigin().x(), t.getOrigin().y(), t.getOrigin().z(), m[0][0], m[0][1], m[0][2],
                       m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2], lin.x(), lin.y(), lin.z(),
                       ang.x(), ang.y(), ang.z()});
  }
  return s;
}

Status BulletSimulator::RestoreState(const SimState& state) {
  if (!built_) return FailedPreconditionError("RestoreState called before Build");
  if (state.backend != kBackend) {
    return InvalidArgumentError("state was saved by backend '" + state.backend +
                                "'; the bullet backend restores only its own states");
  }
  const auto& v = state.values;
  size_t expected = 15 + 7 * scene_.bodies.size() + 3 * scene_.sites.size() + 18 * rigids_.size();
  if (v.size() < 4 || v[0] != kStateVersion || v[1] != scene_.bodies.size() ||
      v[2] != scene_.sites.size() || v[3] != rigids_.size() || v.size() != expected) {
    return InvalidArgumentError("state does not fit this scene: expected version 1 with " +
                                std::to_string(expected) + " values for " +
                                std::to_string(scene_.bodies.size()) + " bodies, got " +
                                std::to_string(v.size()) + " values");
  }
  for (double x : v) {
    if (!std::isfinite(x)) return InvalidArgumentError("state holds a non-finite value");
  }
  size_t i = 4;
  time_ = v[i++];
  mocap_ = {v[i], v[i + 1], v[i + 2]};
  i += 3;
  grip_ = v[i++];
  HandDrive::Vec arm{v[i], v[i + 1], v[i + 2]}, arm_v{v[i + 3], v[i + 4], v[i + 5]};
  i += 6;
  drive_.set_arm(arm, arm_v);
  for (auto& p : zero_poses_) {
    p.pos = {v[i], v[i + 1], v[i + 2]};
    p.quat = {v[i + 3], v[i + 4], v[i + 5], v[i + 6]};
    i += 7;
  }
  for (auto& p : site_pos_) {
    p = {v[i], v[i + 1], v[i + 2]};
    i += 3;
  }
  for (auto& rigid : rigids_) {
    btMatrix3x3 m(v[i + 3], v[i + 4], v[i + 5], v[i + 6], v[i + 7], v[i + 8], v[i + 9], v[i + 10], v[i + 11]);
    btTransform t(m, btVector3(v[i], v[i + 1], v[i + 2]));
    // setCenterOfMassTransform also refreshes the world inertia tensor, as a step would
    rigid->body->setCenterOfMassTransform(t);
    rigid->body->setLinearVelocity(btVector3(v[i + 12], v[i + 13], v[i + 14]));
    rigid->body->setAngularVelocity(btVector3(v[i + 15], v[i + 16], v[i + 17]));
    rigid->body->setInterpolationLinearVelocity(rigid->body->getLinearVelocity());
    rigid->body->setInterpolationAngularVelocity(rigid->body->getAngularVelocity());
    rigid->body->clearForces();
    i += 18;
  }
  UpdateJointFrames();
  DropContactCaches();
  reset_ = true;
  return OkStatus();
}

}  // namespace demogen::bullet
