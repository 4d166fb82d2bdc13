// One trial in phases (private to the experiment module): the class trial.cc runs, its walk
// in trial_walk.cc.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "legi/common/cpu_clock.h"
#include "legi/control/manipulation.h"
#include "legi/control/stance.h"
#include "legi/experiment/control_loop.h"
#include "legi/experiment/trial.h"
#include "legi/kinematics/leg_chain.h"
#include "legi/mission/mission.h"
#include "legi/mission/walk_path.h"
#include "legi/sensor/depth_camera.h"
#include "observers/bag.h"
#include "observers/fault_schedule.h"
#include "observers/perception.h"
#include "observers/time_series.h"
#include "observers/tip_tracking.h"
#include "observers/video.h"
#include "observers/walk_watch.h"

namespace legi::experiment::internal {

class TrialRun {
 public:
  TrialRun(const scenario::Scenario& s, const TrialOptions& o);
  TrialRecord Run();

 private:
  void Settle();
  void StandLooking(bool leave_out_legs = false);
  void Look();
  // one manipulation on what perception reported; false when there is to be no other.
  // for_walk: on the look before the walk, a box in the walk's way though out of the corridor
  // behaviour: the one to run (default: the scenario's)
  bool Attempt(int attempt, bool for_walk = false,
               const scenario::BehaviourSpec* behaviour = nullptr);
  // a walk's look (number `look`, from 1), the path from it, shown in the video and noted in
  // the record's obstacles
  mission::WalkPath PlanTheWalk(const scenario::WalkSpec& rest, int look);
  void WalkAround(WalkWatch* watch, double* odometry_m);  // odometry_m: along the line
  bool WalkParts(const std::vector<mission::WalkLeg>& parts, WalkWatch* watch, double* progress);
  void RecordFirstAttempt(const control::ManipulationController& ctl,
                          const scenario::BehaviourSpec& b, const std::vector<int>& legs);
  void RecordAttemptEnd(const control::ManipulationController& ctl, const std::vector<int>& legs,
                        double t0);
  void Observe();
  void Walk();
  void EnsureLog();  // run --log: the time series, from the first manipulation or walk on
  void Finish();
  // the outcome from the physics now: after the first attempt (final false) and at the end;
  // poses gets every object's pose, body frame at start; at the end, in_path_at_end_ the
  // obstacle left in the path corridor
  scenario::Outcome ScoreNow(bool final, std::vector<std::array<double, 3>>* poses);
  bool Fell() const;
  // the nearest obstacle in corridor c (index into the world's objects, -1 when none)
  int ObstaclesIn(const Corridor& c, std::vector<std::array<double, 3>>* poses) const;
  // the scorer's, for each obstacle's own course (TrialRecord::Obstacle): the object a look's
  // box stands for (the one whose true centre is nearest the box's, within kMatchM; -1 none),
  // the torso's travel along the line now, and what the robot did about object i
  int ObjectSeen(const perception::Detection& det) const;
  double TravelNow() const;
  void ObstacleAction(int i, const std::string& action);
  void NoteThePlan(const mission::WalkPath& path);  // a walk look's plan, about what it saw
  void ObstaclesAtTheEnd();

  const scenario::Scenario& s_;
  const TrialOptions& o_;
  const TrialSeeds seeds_;  // the trial's seed and its streams
  std::chrono::steady_clock::time_point wall0_ = std::chrono::steady_clock::now();
  double cpu0_ = ThreadCpuMs();
  TrialRecord r_;
  scenario::BehaviourSpec behaviour_;
  scenario::BehaviourSpec at_feet_;  // walk.around: walk.at_feet_behaviour
  scenario::ServoConfig servo_;
  scenario::ControllerConfig controller_;  // the controller's own calibration
  // walk.around: the walk looks' perception (its own passthrough), none without
  const std::optional<scenario::PerceptionParams> walk_look_;
  sim::WorldSpec world_;
  sim::Simulation sim_;
  kinematics::RobotKinematics kin_;
  control::StanceController stance_;
  mission::Mission mission_;  // the robot's decisions: detections and bus readings only
  sensor::DepthCamera camera_;
  ControlLoop loop_;
  Perception perception_;
  TipTracking tracking_;
  FaultSchedule faults_;
  std::unique_ptr<Video> video_;
  std::unique_ptr<TimeSeries> log_;
  std::unique_ptr<Bag> bag_;

  sim::TorsoPose start_;  // the settled torso: the body frame "at start"
  Corridor reachable_;    // the scorer's: the corridor's part the front legs can work in
  int nearest_ = -1;      // the nearest obstacle at start (world object), -1 when none
  int in_path_at_end_ = -1;  // the nearest obstacle in the corridor at the end, -1 when none
  bool manipulated_ = false;
  bool last_fault_abort_ = false;
  bool walk_refused_ = false;  // the scenario's walk was not made: no way past within the lane
  int refused_at_ = -1;        // the object the walk refused at (the scorer's match), -1 none
  std::set<int> touched_;  // the objects the robot touched while walking (WalkWatch)
  bool may_retry_ = true;  // the mission allows another attempt after the last one
  bool may_act_ = true;    // the mission allows another manipulation at all (the walk's pushes)
  double drift_ = 0;  // metre: the torso's horizontal displacement before any walk
};

}  // namespace legi::experiment::internal
