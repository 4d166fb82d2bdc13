// The robot's leg chains read from its URDF (RobotKinematics::FromUrdf): the only part of the
// kinematics that needs urdfdom.
#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "legi/common/error.h"
#include "legi/kinematics/leg_chain.h"

namespace legi::kinematics {
namespace {

Eigen::Isometry3d ToIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return t;
}

// the file parsed by urdfdom, or an InputError saying why not
urdf::ModelInterfaceSharedPtr ParseUrdfFile(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "", "no such file");
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  // urdfdom reports why through console_bridge, on several lines of stderr: keep its first
  // error for our one line instead
  struct FirstError : console_bridge::OutputHandler {
    std::string text;
    void log(const std::string& t, console_bridge::LogLevel level, const char*, int) override {
      if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && text.empty()) text = t;
    }
  } first_error;
  console_bridge::useOutputHandler(&first_error);
  struct Restore {
    ~Restore() { console_bridge::restorePreviousOutputHandler(); }
  } restore;
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(ss.str());
  if (!model) {
    std::string why = first_error.text.empty() ? "urdfdom could not parse it" : first_error.text;
    std::replace(why.begin(), why.end(), '\n', ' ');
    throw InputError(path, "", "not a valid URDF: " + why);
  }
  return model;
}

// the joints from the root down to `link`
std::vector<urdf::JointConstSharedPtr> JointsFromRoot(const urdf::ModelInterface& model,
                                                      urdf::LinkConstSharedPtr link) {
  std::vector<urdf::JointConstSharedPtr> up;
  while (link && link->parent_joint) {
    up.push_back(link->parent_joint);
    link = model.getLink(link->parent_joint->parent_link_name);
  }
  std::reverse(up.begin(), up.end());
  return up;
}

// a revolute joint with its limits (its origin is set by the caller)
ChainJoint ToChainJoint(const urdf::Joint& j, const std::string& path) {
  if (j.type != urdf::Joint::REVOLUTE) {
    throw InputError(path, "joint " + j.name, "only revolute and fixed joints are supported");
  }
  if (!j.limits) throw InputError(path, "joint " + j.name, "has no <limit>");
  ChainJoint cj;
  cj.name = j.name;
  cj.axis = Eigen::Vector3d(j.axis.x, j.axis.y, j.axis.z).normalized();
  cj.lower = j.limits->lower;
  cj.upper = j.limits->upper;
  cj.effort = j.limits->effort;
  cj.velocity = j.limits->velocity;
  return cj;
}

// leg li's chain: its 5 revolute joints from the root to its tip link, named as the robot's
LegChain ReadLegChain(const urdf::ModelInterface& model, const std::string& path, int li) {
  std::string leg = kLegNames[li];
  std::string tip = leg + "_tip";
  urdf::LinkConstSharedPtr link = model.getLink(tip);
  if (!link) throw InputError(path, "link " + tip, "missing");
  // walk from the tip up to the root, then fold fixed joints into their neighbours
  Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  std::vector<ChainJoint> joints;
  for (const auto& j : JointsFromRoot(model, link)) {
    Eigen::Isometry3d origin = pending * ToIsometry(j->parent_to_joint_origin_transform);
    if (j->type == urdf::Joint::FIXED) {
      pending = origin;
      continue;
    }
    ChainJoint cj = ToChainJoint(*j, path);
    if (joints.empty()) {
      mount = origin;
      cj.origin = Eigen::Isometry3d::Identity();
    } else {
      cj.origin = origin;
    }
    joints.push_back(cj);
    pending = Eigen::Isometry3d::Identity();
  }
  if (joints.size() != kJointsPerLeg) {
    throw InputError(path, "leg " + leg,
                     "expected 5 revolute joints, found " + std::to_string(joints.size()));
  }
  for (int k = 0; k < kJointsPerLeg; ++k) {
    std::string want = JointName(li * kJointsPerLeg + k);
    if (joints[k].name != want) {
      throw InputError(path, "joint " + joints[k].name, "expected " + want + " at this place");
    }
  }
  return LegChain(leg, mount, joints, pending);
}

}  // namespace

RobotKinematics RobotKinematics::FromUrdf(const std::string& path) {
  urdf::ModelInterfaceSharedPtr model = ParseUrdfFile(path);
  if (!model->getRoot() || model->getRoot()->name != "base_link") {
    throw InputError(path, "link base_link", "the root link must be base_link");
  }
  RobotKinematics rk;
  {
    const urdf::LinkConstSharedPtr root = model->getRoot();
    const auto box = root->collision && root->collision->geometry
                         ? std::dynamic_pointer_cast<const urdf::Box>(root->collision->geometry)
                         : nullptr;
    if (!box) throw InputError(path, "link base_link", "needs a box collision geometry (the torso)");
    rk.torso_half_extents_ = 0.5 * Eigen::Vector3d(box->dim.x, box->dim.y, box->dim.z);
    const urdf::Vector3& c = root->collision->origin.position;
    rk.torso_center_ = Eigen::Vector3d(c.x, c.y, c.z);
  }
  for (const auto& kv : model->links_) {
    if (kv.second->inertial) rk.total_mass_kg_ += kv.second->inertial->mass;
  }
  for (int li = 0; li < kLegs; ++li) rk.legs_[li] = ReadLegChain(*model, path, li);
  return rk;
}

}  // namespace legi::kinematics
