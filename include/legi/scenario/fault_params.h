// Faults injected into a trial (`faults:` in a scenario): what goes wrong with the sensor, the
// servo bus and the floor, so that a scenario can check the system still ends safely.
//
// Plain data, all off by default; parsed strictly like the rest of the scenario (unknown keys,
// wrong types and impossible values throw legi::InputError naming the file and the key, for
// example "faults.camera.drop_fraction").
//
//   faults:
//     camera:
//       drop_fraction: 0.3        # due frames that never arrive
//       stale_fraction: 0.2       # frames that arrive again later (the previous frame, its stamp)
//       extra_noise_mm: 3         # Gaussian depth noise on every valid pixel, on top of the D435's
//       pose_error:               # the camera's true mount differs from the calibration
//         position_mm: [5, -5, 5] # body frame
//         rpy_deg: [1, 2, 1]      # roll, pitch, yaw about the body axes
//     servos:
//       effort_noise_counts: 30   # extra Gaussian noise on every load reading, register counts
//       dropout_fraction: 0.05    # bus cycles in which a servo's status packet is lost
//       shutdown:                 # a servo that shuts down mid-motion (input voltage error)
//         joint: AL_femur         # <leg>_<joint>, or "manipulating_<joint>" for the leg chosen
//         after_motion_s: 1.5     # second after the first manipulation starts
//     slippery_patch:             # a low-friction sheet under a stance leg's foot
//       leg: BL
//       friction: 0.1
//       size_mm: 200
#pragma once

#include <array>
#include <string>

namespace YAML {
class Node;
}

namespace legi::scenario {

struct CameraFaults {
  double drop_fraction = 0;   // of due frames, never delivered
  double stale_fraction = 0;  // of delivered frames, the previous frame again (same stamp)
  double extra_noise_m = 0;   // metre, sigma of extra Gaussian depth noise per valid pixel
  std::array<double, 3> pose_error_m{};     // true mount minus calibration, body frame
  std::array<double, 3> pose_error_rad{};   // roll, pitch, yaw (about fixed body x, y, z)
  bool any() const;
};

struct ServoFaults {
  double effort_noise_counts = 0;  // extra reading noise, register counts (sigma)
  double dropout_fraction = 0;     // per servo and bus cycle, the status packet is lost
  bool has_shutdown = false;
  std::string shutdown_leg;        // "AL".."CR", or "manipulating"
  int shutdown_joint = 0;          // 0..4: coxa, coxat, femur, tibia, tarsus
  double shutdown_after_motion_s = 0;
  bool any() const;
};

struct SlipperyPatch {
  bool enabled = false;
  std::string leg;           // the stance foot it lies under
  double friction = 0.1;     // sliding friction of the feet on it
  double size_m = 0.2;       // side of the square sheet
};

struct FaultParams {
  CameraFaults camera;
  ServoFaults servos;
  SlipperyPatch slippery_patch;
  bool any() const { return camera.any() || servos.any() || slippery_patch.enabled; }
};

// Reads a `faults:` mapping (found at `path`). Throws legi::InputError naming file and key.
FaultParams ReadFaultParams(const YAML::Node& node, const std::string& file,
                            const std::string& path = "faults");

}  // namespace legi::scenario
