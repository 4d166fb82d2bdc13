// Legipulation behaviours as data (models/behaviours.yaml): plain structs, validated.
#pragma once

#include "legi/scenario/model_overrides.h"

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace legi::scenario {

// A point the tip visits, in the leg's mirrored frame (x forward, y to the leg's side, z up).
struct PointSpec {
  enum class From { kKey, kBody, kStart };
  From from = From::kKey;
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
};

struct ThroughSpec {
  std::string point;
  double t = 0.5;
};

struct SegmentSpec {
  std::string name;
  int order = 2;
  std::string to;
  std::vector<ThroughSpec> through;
  bool paper_formula = false;
};

struct BehaviourSpec {
  std::string name;
  std::string description;
  bool both_legs = false;  // "both": each front leg on its own (mirrored) trajectory
  // "own_side": one leg, the front leg on the obstacle's side (else "one": the other one,
  // which sweeps it towards the side it leans to)
  bool own_side = false;
  int key_point = 4;       // the paper's numbering, 1..5, for the left leg
  // metre per second: the tip's speed along the behaviour's segments (the push); 0.15 is the
  // middle of the sweep speeds that worked on the prototype (docs/robot.md: 0.12-0.18 m/s)
  double tip_speed_m_s = 0.15;
  std::map<std::string, PointSpec> points;
  std::vector<SegmentSpec> segments;
};

// Reads a behaviours file. Throws legi::InputError naming the file and the key.
std::map<std::string, BehaviourSpec> LoadBehaviours(const std::string& path,
                                                    const ModelOverrides& o = {});

}  // namespace legi::scenario
