// The bag observer's larger pieces (observers/bag.h): its latched topics and its markers.
#include "observers/bag.h"

namespace legi::experiment::internal {
namespace {

rosbag::Marker Shape(const char* ns, int id, rosbag::Marker::Shape shape,
                     std::array<float, 4> rgba) {
  rosbag::Marker m;
  m.ns = ns;
  m.id = id;
  m.shape = shape;
  m.rgba = rgba;
  return m;
}

}  // namespace

void Bag::Start(double t_s) {
  started_ = true;
  writer_.RobotDescription(t_s, frames_.text());
  std::vector<rosbag::Transform> fixed = frames_.fixed();
  // camera_link (x forward, y left, z up) -> camera_depth_frame (the same) ->
  // camera_depth_optical_frame (x right, y down, z forward), as the RealSense driver has them
  Eigen::Matrix3d link_from_optical;
  link_from_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d optical = Eigen::Isometry3d::Identity();
  optical.linear() = link_from_optical;
  fixed.push_back(
      {rosbag::kBaseFrame, rosbag::kCameraLink, body_from_optical_ * optical.inverse()});
  fixed.push_back({rosbag::kCameraLink, rosbag::kCameraDepthFrame, Eigen::Isometry3d::Identity()});
  fixed.push_back({rosbag::kCameraDepthFrame, rosbag::kCameraOpticalFrame, optical});
  writer_.StaticTransforms(t_s, fixed);
}

void Bag::StartAttempt(const sim::Simulation& sim, const perception::Detection& det,
                       const control::ManipulationController& ctl) {
  CpuScope cpu(&cpu_ms);
  overload_seen_ = fault_seen_ = false;
  phase_.reset();
  actual_.clear();
  // the body frame where perception saw it: the torso's position and heading then (as the
  // video draws it)
  const sim::TorsoPose now = sim.Torso();
  Eigen::Isometry3d odom_from_body = Eigen::Isometry3d::Identity();
  odom_from_body.translation() = now.position;
  odom_from_body.linear() = Eigen::AngleAxisd(now.yaw_rad, Eigen::Vector3d::UnitZ()).matrix();
  using S = rosbag::Marker::Shape;
  std::vector<rosbag::Marker> markers;
  rosbag::Marker box = Shape("detected_box", 0, S::kCube, {0.2f, 0.6f, 1.0f, 0.5f});
  box.pose = odom_from_body;
  box.pose.translate(det.box.center_m);
  box.pose.rotate(Eigen::AngleAxisd(det.box.yaw_rad, Eigen::Vector3d::UnitZ()));
  box.scale = det.box.size_m;
  markers.push_back(box);
  rosbag::Marker keys = Shape("key_points", 0, S::kSphereList, {1.0f, 0.3f, 0.3f, 1.0f});
  keys.pose = odom_from_body;
  keys.scale = Eigen::Vector3d::Constant(0.02);
  keys.points.assign(det.key_points_m.begin(), det.key_points_m.end());
  markers.push_back(keys);
  // the key point the controller used, and the tip paths it planned (with the body's shift)
  const Eigen::Vector3d shift(ctl.shift().x(), ctl.shift().y(), 0);
  rosbag::Marker chosen = Shape("chosen_key_point", 0, S::kSphere, {1.0f, 0.9f, 0.0f, 1.0f});
  chosen.pose = odom_from_body;
  chosen.pose.translate(ctl.plans()[0].key_point_m + shift);
  chosen.scale = Eigen::Vector3d::Constant(0.035);
  markers.push_back(chosen);
  int id = 0;
  for (const auto& plan : ctl.plans()) {
    rosbag::Marker path = Shape("planned_tip_path", id++, S::kLineStrip, {0.2f, 1.0f, 0.2f, 1.0f});
    path.pose = odom_from_body;
    path.scale = Eigen::Vector3d::Constant(0.005);
    for (double t = 0; t <= plan.trajectory.duration(); t += 0.05) {
      path.points.push_back(plan.trajectory.Sample(t).position + shift);
    }
    markers.push_back(path);
  }
  writer_.Markers(sim.time(), markers);
}

void Bag::EndAttempt(const sim::Simulation& sim) {
  CpuScope cpu(&cpu_ms);
  rosbag::Marker path =
      Shape("actual_tip_path", 0, rosbag::Marker::Shape::kLineStrip, {1.0f, 0.5f, 0.0f, 1.0f});
  path.scale = Eigen::Vector3d::Constant(0.005);
  path.points = actual_;
  writer_.Markers(sim.time(), {path});
}

}  // namespace legi::experiment::internal
