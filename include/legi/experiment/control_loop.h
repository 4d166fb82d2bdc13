// The loop every trial (and every test of the controller in the simulation) runs: the servos'
// bus cycles at the bus rate, the controller ticked on each cycle's readings (what the robot's
// controller gets: the encoders of the last status packets, the present currents, which packets
// arrived, the hardware errors), its goals sent to the servos, and the physics stepped in
// between at 1 kHz. With the default servo figures a bus cycle is every 10 ms: the 100 Hz loop.
//
// What a trial does besides (the camera and perception, the video, the time series, the
// injected faults, the tip metrics) are observers of this loop. A simulation that diverges or
// raises a MuJoCo warning ends the loop with legi::RunError.
#pragma once

#include <algorithm>
#include <vector>

#include "legi/control/manipulation.h"
#include "legi/control/walk.h"
#include "legi/sim/world.h"

namespace legi::experiment {

// One control cycle of a manipulation, as the observers see it.
struct Cycle {
  double t_s;                                   // second, since the manipulation began
  const control::BusReadings& bus;              // what the controller read
  const control::ControlOutput& out;            // what it decided
  const control::ManipulationController& ctl;   // after its tick
};

// One control cycle of a walk.
struct WalkCycle {
  double t_s;                             // second, since the walk began
  const control::BusReadings& bus;
  const control::WalkOutput& out;
  const control::WalkController& ctl;
};

class LoopObserver {
 public:
  virtual ~LoopObserver() = default;
  // before each physics step (the camera renders here)
  virtual void BeforeStep(sim::Simulation&) {}
  // after each physics step
  virtual void AfterStep(sim::Simulation&) {}
  // each bus cycle, standing, manipulating or walking: what the controller read (the bag's
  // joint states)
  virtual void OnBusCycle(sim::Simulation&, const control::BusReadings&) {}
  // each control cycle of a manipulation, after the controller's tick and before its goals
  // reach the servos (an injected fault acts here)
  virtual void OnCycle(sim::Simulation&, const Cycle&) {}
  // each control cycle of a walk, after the controller's tick
  virtual void OnWalkCycle(sim::Simulation&, const WalkCycle&) {}
};

// The bus as the controller reads it after a bus cycle.
control::BusReadings ReadBus(const sim::Simulation& sim);

class ControlLoop {
 public:
  // bus_period_s: the servos' bus period (ServoConfig::bus_period_s), at least one step
  ControlLoop(sim::Simulation& sim, double bus_period_s);

  // observers in the order they are called; not owned
  void Observe(LoopObserver* observer) { observers_.push_back(observer); }
  void Unobserve(LoopObserver* observer) {
    observers_.erase(std::remove(observers_.begin(), observers_.end(), observer), observers_.end());
  }

  // A reading at or over its threshold while the robot stands (the first of each Stand): the
  // monitor watches every servo in every phase. Standing has no motion to abandon; the
  // mission's decisions read the same bus and do not act or walk on an overloaded servo.
  struct StandEvent {
    double time_s = 0;  // simulation time
    int joint = -1;     // OpenSHC order
    double effort = 0;  // the reading
  };

  // stand for `seconds`: a bus cycle every bus period (the first at once), the servos holding
  // the goals they have, every reading watched against the supporting legs' threshold
  void Stand(double seconds);
  const std::vector<StandEvent>& stand_events() const { return stand_events_; }
  // the physics steps Stand(seconds) runs
  int StandSteps(double seconds) const;
  // run the controller to its end (ctl.done()); throws legi::RunError after max_s seconds
  void Manipulate(control::ManipulationController& ctl, double max_s);
  // walk to the controller's end (ctl.done()); throws legi::RunError after max_s seconds
  void Walk(control::WalkController& ctl, double max_s);

  sim::Simulation& sim() { return sim_; }
  int bus_steps() const { return bus_steps_; }
  // bus cycles run so far (standing, manipulating, walking)
  int64_t bus_cycles() const { return bus_cycles_; }
  // largest torso tilt from vertical after any step so far, degree
  double max_tilt_deg() const { return max_tilt_deg_; }
  // CPU time so far, millisecond: the physics steps (the servos' torques included, and the
  // bus cycles) and the controller's ticks (its IK included); the observers keep their own
  double physics_cpu_ms() const { return physics_cpu_ms_; }
  double control_cpu_ms() const { return control_cpu_ms_; }

 private:
  void Step();
  // a controller ticked on each bus cycle's readings until done, its goals to the servos;
  // notify(t, bus, output) for the observers
  template <typename Controller, typename Notify>
  void Run(Controller& ctl, double max_s, const char* what, Notify notify);

  sim::Simulation& sim_;
  int bus_steps_;
  int64_t bus_cycles_ = 0;
  double max_tilt_deg_ = 0;
  double physics_cpu_ms_ = 0, control_cpu_ms_ = 0;
  std::vector<LoopObserver*> observers_;
  std::vector<StandEvent> stand_events_;
};

}  // namespace legi::experiment
