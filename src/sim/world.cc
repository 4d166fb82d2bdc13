#include "legi/sim/world.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "legi/common/error.h"

namespace legi::sim {

std::unique_ptr<mjModel, ModelDeleter> CompileMjcf(const std::string& xml, const std::string& name) {
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(xml.size())) != 0) {
    throw RunError("MuJoCo VFS: cannot create " + name);
  }
  int i = mj_findFileVFS(vfs.get(), name.c_str());
  std::memcpy(vfs->filedata[i], xml.data(), xml.size());
  char error[1024] = {0};
  mjModel* m = mj_loadXML(name.c_str(), vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (!m) throw RunError(std::string("MuJoCo could not compile the world: ") + error);
  return std::unique_ptr<mjModel, ModelDeleter>(m);
}

RobotIndex RobotIndex::Lookup(const mjModel* m) {
  auto id = [&](int type, const std::string& name) {
    int i = mj_name2id(m, type, name.c_str());
    if (i < 0) throw RunError("model has no " + std::string(mju_type2Str(type)) + " '" + name + "'");
    return i;
  };
  RobotIndex r;
  r.root_body = id(mjOBJ_BODY, "base_link");
  int root_joint = id(mjOBJ_JOINT, "root");
  r.root_qpos = m->jnt_qposadr[root_joint];
  r.root_dof = m->jnt_dofadr[root_joint];
  for (int l = 0; l < kLegs; ++l) {
    for (int j = 0; j < kJointsPerLeg; ++j) {
      std::string base = std::string(kLegNames[l]) + "_" + kJointTypeNames[j];
      int k = JointIndex(l, j);
      r.joint[k] = id(mjOBJ_JOINT, base + "_joint");
      if (m->jnt_type[r.joint[k]] != mjJNT_HINGE) throw RunError(base + "_joint is not a hinge");
      r.qpos[k] = m->jnt_qposadr[r.joint[k]];
      r.dof[k] = m->jnt_dofadr[r.joint[k]];
      r.actuator[k] = id(mjOBJ_ACTUATOR, base);
      r.leg_bodies[l].push_back(id(mjOBJ_BODY, base));
    }
    r.tip_site[l] = id(mjOBJ_SITE, std::string(kLegNames[l]) + "_tip");
  }
  r.camera = id(mjOBJ_CAMERA, "d435");
  r.stance_key = id(mjOBJ_KEY, "stance");
  r.torso_geom = id(mjOBJ_GEOM, "torso");
  return r;
}

namespace {

// the world compiled and its robot found, or bad input in the robot's MJCF (what the builder
// adds is tested; a failure here comes from the file it was given)
std::unique_ptr<mjModel, ModelDeleter> CompileWorld(const WorldSpec& world) {
  try {
    auto m = CompileMjcf(world.xml);
    RobotIndex::Lookup(m.get());
    return m;
  } catch (const RunError& e) {
    if (world.mjcf_file.empty()) throw;
    std::string why = e.what();
    std::replace(why.begin(), why.end(), '\n', ' ');
    throw InputError(world.mjcf_file, "", why);
  }
}

}  // namespace

Simulation::Simulation(const WorldSpec& world, const scenario::ServoConfig& servos)
    : world_(world), model_(CompileWorld(world)), data_(mj_makeData(model_.get())),
      index_(RobotIndex::Lookup(model_.get())), servos_(kJoints, servos) {
  const mjModel* m = model_.get();
  for (int k = 0; k < kJoints; ++k) {
    stance_.push_back(m->key_qpos[index_.stance_key * m->nq + index_.qpos[k]]);
  }
  for (const auto& o : world_.objects) {
    int b = mj_name2id(m, mjOBJ_BODY, ("obj_" + o.spec.name).c_str());
    if (b < 0) throw RunError("model has no body 'obj_" + o.spec.name + "'");
    object_bodies_.push_back(b);
  }
  // the nominal robot, and the plant at it until a draw
  for (int k = 0; k < kJoints; ++k) {
    nominal_friction_.push_back(m->dof_frictionloss[index_.dof[k]]);
    nominal_damping_.push_back(m->dof_damping[index_.dof[k]]);
  }
  const int root = m->body_rootid[index_.root_body];
  for (int b = 1; b < m->nbody; ++b) {
    if (m->body_rootid[b] != root || m->body_mass[b] <= 0) continue;
    link_bodies_.push_back(b);
    nominal_mass_.push_back(m->body_mass[b]);
    for (int i = 0; i < 3; ++i) nominal_inertia_.push_back(m->body_inertia[3 * b + i]);
  }
  BuildPlant(scenario::PlantSpread{0, 0, 0, 0, 0, 0, 0, 0}, 0);
}

void Simulation::BuildPlant(const scenario::PlantSpread& spread, uint64_t plant_seed) {
  mjModel* m = model_.get();
  std::vector<ServoPlant> nominal;
  for (int k = 0; k < kJoints; ++k) {
    nominal.push_back(ServoPlant::Nominal(servos_.config().ForJoint(JointType(k))));
  }
  std::vector<std::string> names;
  for (int b : link_bodies_) {
    const char* n = mj_id2name(m, mjOBJ_BODY, b);
    names.push_back(n ? n : "body" + std::to_string(b));
  }
  Rng rng(plant_seed);
  plant_ = DrawPlant(spread, nominal, nominal_friction_, nominal_damping_, names, nominal_mass_,
                     rng);
  servos_.SetPlant(plant_.servos);
  for (int k = 0; k < kJoints; ++k) {
    m->dof_frictionloss[index_.dof[k]] = plant_.joint_friction_nm[k];
    m->dof_damping[index_.dof[k]] = plant_.joint_damping[k];
    // the motor's own limit is the unit's stall torque, not the MJCF's nominal ctrlrange
    const int a = index_.actuator[k];
    m->actuator_ctrlrange[2 * a] = -plant_.servos[k].stall_torque_nm;
    m->actuator_ctrlrange[2 * a + 1] = plant_.servos[k].stall_torque_nm;
  }
  for (size_t i = 0; i < link_bodies_.size(); ++i) {
    const int b = link_bodies_[i];
    const double scale = plant_.link_mass_kg[i] / nominal_mass_[i];
    m->body_mass[b] = plant_.link_mass_kg[i];
    for (int j = 0; j < 3; ++j) m->body_inertia[3 * b + j] = scale * nominal_inertia_[3 * i + j];
  }
  // the derived constants (subtree masses, inverse weights) for the new masses
  mj_setConst(m, data_.get());
  Reset(0);
}

void Simulation::Reset(uint64_t servo_seed) {
  mj_resetDataKeyframe(model_.get(), data_.get(), index_.stance_key);
  mj_forward(model_.get(), data_.get());
  servos_.Reset(stance_, servo_seed);
}

void Simulation::Step() {
  mjData* d = data_.get();
  for (int k = 0; k < kJoints; ++k) {
    q_[k] = d->qpos[index_.qpos[k]];
    qd_[k] = d->qvel[index_.dof[k]];
  }
  servos_.Update(q_.data(), qd_.data(), tau_.data(), model_->opt.timestep);
  for (int k = 0; k < kJoints; ++k) d->ctrl[index_.actuator[k]] = tau_[k];
  mj_step(model_.get(), d);
}

JointArray Simulation::JointPositions() const {
  JointArray q;
  for (int k = 0; k < kJoints; ++k) q[k] = data_->qpos[index_.qpos[k]];
  return q;
}

JointArray Simulation::EffortReadings() const {
  JointArray e;
  for (int k = 0; k < kJoints; ++k) e[k] = servos_.reading(k);
  return e;
}

void Simulation::BusCycle() {
  JointArray q = JointPositions();
  servos_.BusCycle(q.data());
}

JointArray Simulation::PositionReadings() const {
  JointArray q;
  for (int k = 0; k < kJoints; ++k) q[k] = servos_.position_reading(k);
  return q;
}

double YawOf(const double* q) {
  return std::atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] * q[2] + q[3] * q[3]));
}

std::array<double, 3> Simulation::ObjectPose(int i) const {
  int b = object_bodies_.at(i);
  const mjtNum* p = data_->xpos + 3 * b;
  return {p[0], p[1], YawOf(data_->xquat + 4 * b)};
}

TorsoPose Simulation::Torso() const {
  const mjtNum* p = data_->qpos + index_.root_qpos;
  const mjtNum* q = p + 3;
  TorsoPose t;
  t.position = Eigen::Vector3d(p[0], p[1], p[2]);
  t.orientation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  t.yaw_rad = YawOf(q);
  const double zz = 1 - 2 * (q[1] * q[1] + q[2] * q[2]);
  t.tilt_deg = std::acos(std::clamp(zz, -1.0, 1.0)) * 180.0 / M_PI;
  return t;
}

Eigen::Vector3d Simulation::TipInTorso(int leg) const {
  const mjtNum* p = data_->qpos + index_.root_qpos;
  const Eigen::Quaterniond q(p[3], p[4], p[5], p[6]);
  const Eigen::Vector3d site(data_->site_xpos + 3 * index_.tip_site[leg]);
  return q.conjugate() * (site - Eigen::Vector3d(p[0], p[1], p[2]));
}

Eigen::Vector3d Simulation::TorsoHalfExtents() const {
  return Eigen::Vector3d(model_->geom_size + 3 * index_.torso_geom);
}

std::string Simulation::Warnings() const {
  static const char* kNames[mjNWARNING] = {"inertia", "contactfull", "cnstrfull", "vgeomfull",
                                           "badqpos", "badqvel", "badqacc", "badctrl"};
  std::string out;
  for (int i = 0; i < mjNWARNING; ++i) {
    if (data_->warning[i].number > 0) {
      out += (out.empty() ? "" : ", ") + std::string(kNames[i]) + " x" +
             std::to_string(data_->warning[i].number);
    }
  }
  return out;
}

bool Simulation::Diverged() const {
  for (int i = 0; i < model_->nq; ++i) {
    if (!std::isfinite(data_->qpos[i])) return true;
  }
  for (int i = 0; i < model_->nv; ++i) {
    if (!std::isfinite(data_->qvel[i]) || std::abs(data_->qvel[i]) > 1e3) return true;
  }
  return false;
}

void CheckPlacement(const scenario::Scenario& s, const Simulation& sim) {
  const mjModel* m = sim.model();
  // contacts at the stance keyframe, before any step
  std::unique_ptr<mjData, DataDeleter> d(mj_makeData(m));
  mj_resetDataKeyframe(m, d.get(), sim.robot().stance_key);
  mj_forward(m, d.get());
  const auto& objs = sim.object_bodies();
  auto object_of = [&](int body) {
    for (size_t i = 0; i < objs.size(); ++i) {
      if (objs[i] == body) return static_cast<int>(i);
    }
    return -1;
  };
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    if (con.dist > -1e-3) continue;  // touching within a millimetre is not an overlap
    int b1 = m->geom_bodyid[con.geom1], b2 = m->geom_bodyid[con.geom2];
    int o1 = object_of(b1), o2 = object_of(b2);
    if (o1 < 0 && o2 < 0) continue;
    int o = o1 >= 0 ? o1 : o2;
    int other = o1 >= 0 ? b2 : b1;
    std::string key = "objects[" + std::to_string(o) + "].position_mm";
    if (object_of(other) >= 0) {
      throw InputError(s.file, key, "object '" + s.objects[o].name + "' overlaps object '" +
                                        s.objects[object_of(other)].name + "'");
    }
    if (m->body_rootid[other] == sim.robot().root_body) {
      throw InputError(s.file, key, "object '" + s.objects[o].name + "' overlaps the robot (" +
                                        mj_id2name(m, mjOBJ_BODY, other) + ") at stance");
    }
  }
}

}  // namespace legi::sim