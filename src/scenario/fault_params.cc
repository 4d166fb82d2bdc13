#include "legi/scenario/fault_params.h"

#include <yaml-cpp/yaml.h>

#include "legi/scenario/fields.h"
#include "yaml_reader.h"

namespace legi::scenario {

bool CameraFaults::any() const {
  bool pose = false;
  for (int i = 0; i < 3; ++i) pose = pose || pose_error_m[i] != 0 || pose_error_rad[i] != 0;
  return drop_fraction > 0 || stale_fraction > 0 || extra_noise_m > 0 || pose;
}

bool ServoFaults::any() const {
  return effort_noise_counts > 0 || dropout_fraction > 0 || has_shutdown;
}

// the fields are declared in fields.cc (VisitFaults)
FaultParams ReadFaultParams(const YAML::Node& node, const std::string& file,
                            const std::string& path) {
  FaultParams f;
  ReadFields(node, file, path, [&](FieldVisitor& v) { VisitFaults(f, v); });
  return f;
}

}  // namespace legi::scenario
