// The world of a trial: the robot's MJCF plus the scenario's floor and objects, compiled by
// MuJoCo, owned here. Everything outside the simulation layer gets const views or copies.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "legi/common/robot_layout.h"
#include "legi/common/rng.h"
#include "legi/scenario/robot_config.h"
#include "legi/scenario/scenario.h"
#include "legi/sim/plant.h"
#include "legi/sim/servo.h"

namespace legi::sim {

// Where the robot's files are (defaults: the project's models/).
struct ModelFiles {
  std::string mjcf;      // models/weaver/weaver.xml
  std::string servos;    // models/weaver/servos.yaml
  std::string surfaces;  // models/surfaces.yaml
  // models/weaver/controller.yaml: the controller's own (read by the controller, never by the
  // simulation)
  std::string controller;
  static ModelFiles Default();
};

// An object as placed in one trial, after randomisation (world frame, SI).
struct PlacedObject {
  scenario::Object spec;
  double x_m = 0, y_m = 0, yaw_rad = 0;  // world frame
};

// What the world builder decided for one trial.
struct WorldSpec {
  std::string xml;             // complete MJCF
  std::string mjcf_file;       // the robot's MJCF it was built from (for errors)
  std::string surface;
  double object_friction = 0;  // after randomisation
  double object_rolling_m = 0, object_spin_m = 0;  // an object's on the floor (condim 6)
  double tip_friction = 0;         // the feet on the floor
  double tip_object_friction = 0;  // the feet on an object
  std::vector<PlacedObject> objects;
  double robot_x_m = 0, robot_y_m = 0, robot_yaw_rad = 0;
  // a low-friction sheet under a stance foot (scenario faults.slippery_patch), world frame
  bool has_patch = false;
  double patch_x_m = 0, patch_y_m = 0, patch_friction = 0;
};

// Builds the world MJCF of one trial: the scenario's surface and objects, randomised with rng
// (trial seed). Throws legi::InputError for an unknown surface.
WorldSpec BuildWorld(const scenario::Scenario& s, const ModelFiles& files, Rng& rng);

struct ModelDeleter { void operator()(mjModel* m) const { mj_deleteModel(m); } };
struct DataDeleter { void operator()(mjData* d) const { mj_deleteData(d); } };

// Compiles MJCF text (through a MuJoCo virtual file). Throws legi::RunError with MuJoCo's message.
std::unique_ptr<mjModel, ModelDeleter> CompileMjcf(const std::string& xml,
                                                   const std::string& name = "world.xml");

// The robot's indices in a compiled model, looked up once by name (a miss throws with the name).
struct RobotIndex {
  int root_body = -1;
  int root_qpos = -1, root_dof = -1;
  std::array<int, kJoints> qpos{}, dof{}, actuator{}, joint{};  // OpenSHC order, 5 joints per leg
  PerLeg<int> tip_site{};
  PerLeg<std::vector<int>> leg_bodies;  // bodies of each leg (for contact checks)
  int camera = -1;
  int torso_geom = -1;  // the box geom "torso"
  int stance_key = -1;
  static RobotIndex Lookup(const mjModel* m);
};

// The torso's pose in the world.
struct TorsoPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // metre, world frame
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // world from torso
  double yaw_rad = 0;   // heading about world z
  double tilt_deg = 0;  // angle between the torso's z axis and the world's
};

// Yaw about z of a unit quaternion (w, x, y, z).
double YawOf(const double* wxyz);

// A running world: model, data, servos. Steps the physics with the servos in the loop.
class Simulation {
 public:
  Simulation(const WorldSpec& world, const scenario::ServoConfig& servos);

  const mjModel* model() const { return model_.get(); }
  const mjData* data() const { return data_.get(); }
  mjData* mutable_data() { return data_.get(); }
  const RobotIndex& robot() const { return index_; }
  const WorldSpec& world() const { return world_; }
  ServoBank& servos() { return servos_; }
  const ServoBank& servos() const { return servos_; }

  // the robot as built: every servo unit, joint friction and damping and link mass drawn from
  // `spread` around the nominal model (rng seeded with plant_seed, a trial's
  // TrialSeeds::plant()); then Reset. The controller is never given the draw.
  void BuildPlant(const scenario::PlantSpread& spread, uint64_t plant_seed);
  const PlantDraw& plant() const { return plant_; }

  // back to the stance keyframe, servo goals at stance, the servos' noise seeded with
  // servo_seed (a trial's: TrialSeeds::servos())
  void Reset(uint64_t servo_seed);

  // one physics step with the servos in the loop
  void Step();

  double time() const { return data_->time; }
  double timestep() const { return model_->opt.timestep; }

  // robot joint positions and velocities, OpenSHC order (what the servos' encoders read)
  JointArray JointPositions() const;
  // the servos' latest effort readings, OpenSHC order (what the bus delivers)
  JointArray EffortReadings() const;
  // a bus cycle: every servo's status packet (present position and load) read
  void BusCycle();
  // the present positions of the last status packets, OpenSHC order (the encoders as the
  // controller reads them: a lost packet leaves the previous value)
  JointArray PositionReadings() const;
  // stance joint angles from the keyframe
  const std::vector<double>& stance() const { return stance_; }

  // the torso (the free joint's pose)
  TorsoPose Torso() const;
  // the tip site of a leg in the current torso frame, metre (the true tip, for the scorer)
  Eigen::Vector3d TipInTorso(int leg) const;
  // half extents of the torso's box geom, metre (x forward, y left, z up)
  Eigen::Vector3d TorsoHalfExtents() const;

  // object bodies in scenario order
  const std::vector<int>& object_bodies() const { return object_bodies_; }
  // [x, y, yaw] of object i, world frame
  std::array<double, 3> ObjectPose(int i) const;

  // MuJoCo warnings raised so far (d->warning), as text; empty when none
  std::string Warnings() const;
  // NaN or runaway state
  bool Diverged() const;

 private:
  WorldSpec world_;
  std::unique_ptr<mjModel, ModelDeleter> model_;
  std::unique_ptr<mjData, DataDeleter> data_;
  RobotIndex index_;
  ServoBank servos_;
  std::vector<double> stance_;
  std::vector<int> object_bodies_;
  JointArray q_{}, qd_{}, tau_{};
  // the compiled model's figures before any draw, and the draw in force
  std::vector<double> nominal_friction_, nominal_damping_, nominal_mass_, nominal_inertia_;
  std::vector<int> link_bodies_;
  PlantDraw plant_;
};

// Rejects a world whose objects overlap the robot or each other at stance: throws
// legi::InputError naming the scenario file and the object's key.
void CheckPlacement(const scenario::Scenario& s, const Simulation& sim);

}  // namespace legi::sim
