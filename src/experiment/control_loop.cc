#include "legi/experiment/control_loop.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "legi/common/cpu_clock.h"
#include "legi/common/error.h"

namespace legi::experiment {

control::BusReadings ReadBus(const sim::Simulation& sim) {
  control::BusReadings bus;
  bus.positions = sim.PositionReadings();
  bus.efforts = sim.EffortReadings();
  for (int k = 0; k < kJoints; ++k) {
    bus.fresh[k] = sim.servos().fresh(k);
    // a servo with torque off sets the hardware error bit of its status packets
    bus.hardware_error[k] = sim.servos().shutdown(k);
  }
  return bus;
}

ControlLoop::ControlLoop(sim::Simulation& sim, double bus_period_s)
    : sim_(sim),
      bus_steps_(std::max(1, static_cast<int>(std::lround(bus_period_s / sim.timestep())))) {}

void ControlLoop::Step() {
  for (LoopObserver* o : observers_) o->BeforeStep(sim_);
  {
    CpuScope cpu(&physics_cpu_ms_);
    sim_.Step();
  }
  for (LoopObserver* o : observers_) o->AfterStep(sim_);
  if (sim_.Diverged()) throw RunError("simulation diverged at t=" + std::to_string(sim_.time()));
  std::string w = sim_.Warnings();
  if (!w.empty()) throw RunError("MuJoCo warning at t=" + std::to_string(sim_.time()) + ": " + w);
  max_tilt_deg_ = std::max(max_tilt_deg_, sim_.Torso().tilt_deg);
}

int ControlLoop::StandSteps(double seconds) const {
  return static_cast<int>(std::lround(seconds / sim_.timestep()));
}

void ControlLoop::Stand(double seconds) {
  const int steps = StandSteps(seconds);
  // the supporting legs' threshold (the paper's 3200) on every servo
  static const std::array<double, kJointsPerLeg> threshold =
      control::ManipulationParams{}.supporting_threshold;
  bool seen = false;
  for (int i = 0; i < steps; ++i) {
    if (i % bus_steps_ == 0) {
      {
        CpuScope cpu(&physics_cpu_ms_);
        sim_.BusCycle();
      }
      control::BusReadings bus;
      {
        CpuScope cpu(&control_cpu_ms_);
        bus = ReadBus(sim_);
        for (int k = 0; k < kJoints && !seen; ++k) {
          if (bus.fresh[k] && std::abs(bus.efforts[k]) >= threshold[JointType(k)]) {
            stand_events_.push_back({sim_.time(), k, bus.efforts[k]});
            seen = true;
          }
        }
      }
      ++bus_cycles_;
      for (LoopObserver* o : observers_) o->OnBusCycle(sim_, bus);
    }
    Step();
  }
}

template <typename Controller, typename Notify>
void ControlLoop::Run(Controller& ctl, double max_s, const char* what, Notify notify) {
  const double t0 = sim_.time();
  const int max_steps = static_cast<int>(max_s / sim_.timestep());
  for (int step = 0; !ctl.done(); ++step) {
    if (step > max_steps) {
      throw RunError(std::string(what) + " did not finish in " + std::to_string(max_s) + " s");
    }
    if (step % bus_steps_ == 0) {
      const double cpu0 = ThreadCpuMs();
      sim_.BusCycle();
      const control::BusReadings bus = ReadBus(sim_);
      const double cpu1 = ThreadCpuMs();
      const double t = sim_.time() - t0;
      const auto& out = ctl.Tick(t, bus);  // the controller's own, until its next Tick
      physics_cpu_ms_ += cpu1 - cpu0;
      control_cpu_ms_ += ThreadCpuMs() - cpu1;
      ++bus_cycles_;
      for (LoopObserver* o : observers_) o->OnBusCycle(sim_, bus);
      notify(t, bus, out);
      for (int k = 0; k < kJoints; ++k) sim_.servos().SetGoal(k, out.goals[k], out.goal_velocity[k]);
    }
    Step();
  }
}

void ControlLoop::Manipulate(control::ManipulationController& ctl, double max_s) {
  Run(ctl, max_s, "manipulation",
      [&](double t, const control::BusReadings& bus, const control::ControlOutput& out) {
        const Cycle cycle{t, bus, out, ctl};
        for (LoopObserver* o : observers_) o->OnCycle(sim_, cycle);
      });
}

void ControlLoop::Walk(control::WalkController& ctl, double max_s) {
  Run(ctl, max_s, "walk",
      [&](double t, const control::BusReadings& bus, const control::WalkOutput& out) {
        const WalkCycle cycle{t, bus, out, ctl};
        for (LoopObserver* o : observers_) o->OnWalkCycle(sim_, cycle);
      });
}

}  // namespace legi::experiment
