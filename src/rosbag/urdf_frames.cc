// UrdfFrames (legi/rosbag/bag.h): a URDF's joints as transforms, read with urdfdom.
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "legi/common/error.h"
#include "legi/rosbag/bag.h"

namespace legi::rosbag {

UrdfFrames::UrdfFrames(const std::string& urdf_path) {
  std::ifstream in(urdf_path);
  if (!in) throw InputError(urdf_path, "", "no such file");
  std::stringstream ss;
  ss << in.rdbuf();
  text_ = ss.str();
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text_);
  if (!model) throw InputError(urdf_path, "", "not a valid URDF");
  // joints by name (urdfdom's map): the same order in every bag
  for (const auto& [name, j] : model->joints_) {
    const urdf::Pose& o = j->parent_to_joint_origin_transform;
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
    origin.translation() = Eigen::Vector3d(o.position.x, o.position.y, o.position.z);
    origin.linear() =
        Eigen::Quaterniond(o.rotation.w, o.rotation.x, o.rotation.y, o.rotation.z)
            .normalized()
            .toRotationMatrix();
    if (j->type == urdf::Joint::FIXED) {
      fixed_.push_back({j->parent_link_name, j->child_link_name, origin});
      continue;
    }
    if (j->type != urdf::Joint::REVOLUTE && j->type != urdf::Joint::CONTINUOUS &&
        j->type != urdf::Joint::PRISMATIC) {
      throw InputError(urdf_path, "joint " + name, "only fixed, revolute, continuous and "
                                                   "prismatic joints are drawn");
    }
    moving_.push_back({name, j->parent_link_name, j->child_link_name, origin,
                       Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z).normalized(),
                       j->type == urdf::Joint::PRISMATIC});
  }
}

std::vector<Transform> UrdfFrames::Moving(const std::vector<std::string>& names,
                                          const std::vector<double>& positions) const {
  std::vector<Transform> out;
  for (const Joint& j : moving_) {
    const auto at = std::find(names.begin(), names.end(), j.name);
    if (at == names.end()) continue;
    const double q = positions[at - names.begin()];
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    if (j.prismatic) {
      motion.translation() = q * j.axis;
    } else {
      motion.linear() = Eigen::AngleAxisd(q, j.axis).toRotationMatrix();
    }
    out.push_back({j.parent, j.child, j.origin * motion});
  }
  return out;
}

}  // namespace legi::rosbag
