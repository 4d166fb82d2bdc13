// What `legipulate perceive --cloud` needs: camera poses and workspaces from option text, and one
// call from a .pcd file to a Detection.
#pragma once

#include <functional>
#include <string>

#include "legi/perception/cloud.h"
#include "legi/perception/obstacle_detector.h"

namespace legi::perception {

// Pose of the camera *body* frame (x forward, y left, z up; ROS REP 103) in the robot body frame.
struct CameraPose {
  double x_m = 0, y_m = 0, z_m = 0;
  double roll_rad = 0, pitch_rad = 0, yaw_rad = 0;  // R = Rz(yaw) Ry(pitch) Rx(roll)
};

// Weaver's D435 mount (models/weaver/weaver.xml, camera `d435`): 0.19 m ahead of and 0.20 m
// above the body origin, pitched 60 deg down.
CameraPose WeaverD435Pose();

// body_from_optical for a camera pose: the optical frame (x right, y down, z forward) is the
// camera body frame turned so that z_opt = x_cam, x_opt = -y_cam, y_opt = -z_cam.
Eigen::Isometry3d BodyFromOptical(const CameraPose& pose);

// "x y z roll pitch yaw" (metre, degree). Throws legi::InputError(option, "", what).
CameraPose ParseCameraPose(const std::string& text, const std::string& option = "--camera-pose");

// "xmin xmax ymin ymax zmin zmax" (metre, body frame). Throws legi::InputError(option, "", what).
Workspace ParseWorkspace(const std::string& text, const std::string& option = "--workspace");

// The single entry point of `perceive --cloud FILE.pcd`: loads the cloud (camera optical frame),
// places it with camera_pose ("x y z roll pitch yaw"; empty: WeaverD435Pose()), crops it to
// workspace ("xmin xmax ymin ymax zmin zmax"; empty: params.workspace), runs ObstacleDetector
// and, when save_cloud_dir is not empty, writes the input cloud as save_cloud_dir/input.pcd.
// Every option is checked before anything is written. Throws legi::InputError (bad file or
// option) or legi::RunError (cannot write). When `used` is given, it gets the camera pose and
// the workspace the cloud was placed and cropped with (the defaults where none was given).
// repeat > 1 runs the detector that many times on the cloud (RepeatDetection).
struct PcdPlacement {
  CameraPose camera_pose;
  Workspace workspace;
};
Detection PerceivePcd(const std::string& pcd_file, const std::string& camera_pose,
                      const std::string& workspace, PerceptionParams params,
                      const std::string& save_cloud_dir = "", PcdPlacement* used = nullptr,
                      int repeat = 1);

// `perceive --repeat N`: runs `detect` (the same input, the same detector) N - 1 more times after
// *first, the run that is reported, and puts their median stage times in first->warm. Throws
// legi::RunError when a run detects otherwise than the first (the pipeline is deterministic).
void RepeatDetection(int runs, const std::function<Detection()>& detect, Detection* first);

// One line for each workspace limit the detected box reaches within margin_m (a voxel): the
// crop may have cut the object there, and its box and key points with it. Empty when nothing
// was detected or the box is clear of every limit.
std::vector<std::string> WorkspaceWarnings(const Detection& d, const Workspace& w,
                                           double margin_m);

// Writes `cloud` as dir/input.pcd, creating dir (for `perceive --save-cloud DIR`).
void SaveInputCloud(const Cloud& cloud, const std::string& dir);

}  // namespace legi::perception
