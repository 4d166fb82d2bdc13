#include "legi/perception/perceive.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <vector>

#include "legi/common/error.h"

namespace legi::perception {
namespace {

constexpr double kDeg = M_PI / 180.0;  // radian per degree

// exactly n finite numbers separated by blanks (or commas)
std::vector<double> ParseNumbers(const std::string& text, size_t n, const std::string& option,
                                 const std::string& expected) {
  std::string spaced = text;
  for (char& c : spaced) {
    if (c == ',') c = ' ';
  }
  std::istringstream in(spaced);
  std::vector<double> values;
  std::string word;
  while (in >> word) {
    size_t used = 0;
    double v = 0;
    try {
      v = std::stod(word, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != word.size() || !std::isfinite(v)) {
      throw InputError(option, "", "'" + word + "' is not a number (expected \"" + expected +
                                       "\")");
    }
    values.push_back(v);
  }
  if (values.size() != n) {
    throw InputError(option, "", "expected " + std::to_string(n) + " numbers \"" + expected +
                                     "\", got " + std::to_string(values.size()));
  }
  return values;
}

}  // namespace

CameraPose WeaverD435Pose() {
  CameraPose pose;
  pose.x_m = 0.19;
  pose.z_m = 0.20;
  pose.pitch_rad = 60 * kDeg;
  return pose;
}

Eigen::Isometry3d BodyFromOptical(const CameraPose& pose) {
  // camera body frame in the robot body frame (REP 103 roll, pitch, yaw)
  Eigen::Matrix3d body_from_camera =
      (Eigen::AngleAxisd(pose.yaw_rad, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(pose.pitch_rad, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(pose.roll_rad, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();

  // optical axes in the camera body frame: x_opt = -y_cam, y_opt = -z_cam, z_opt = x_cam
  Eigen::Matrix3d camera_from_optical;
  camera_from_optical.col(0) = -Eigen::Vector3d::UnitY();
  camera_from_optical.col(1) = -Eigen::Vector3d::UnitZ();
  camera_from_optical.col(2) = Eigen::Vector3d::UnitX();

  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = body_from_camera * camera_from_optical;
  t.translation() = Eigen::Vector3d(pose.x_m, pose.y_m, pose.z_m);
  return t;
}

CameraPose ParseCameraPose(const std::string& text, const std::string& option) {
  std::vector<double> v = ParseNumbers(text, 6, option, "x y z roll pitch yaw");
  CameraPose pose;
  pose.x_m = v[0];
  pose.y_m = v[1];
  pose.z_m = v[2];
  pose.roll_rad = v[3] * kDeg;
  pose.pitch_rad = v[4] * kDeg;
  pose.yaw_rad = v[5] * kDeg;
  return pose;
}

Workspace ParseWorkspace(const std::string& text, const std::string& option) {
  std::vector<double> v = ParseNumbers(text, 6, option, "xmin xmax ymin ymax zmin zmax");
  if (!(v[0] < v[1] && v[2] < v[3] && v[4] < v[5])) {
    throw InputError(option, "", "every min must be below its max");
  }
  Workspace w;
  w.x_min_m = v[0];
  w.x_max_m = v[1];
  w.y_min_m = v[2];
  w.y_max_m = v[3];
  w.z_min_m = v[4];
  w.z_max_m = v[5];
  return w;
}

std::vector<std::string> WorkspaceWarnings(const Detection& d, const Workspace& w,
                                           double margin_m) {
  std::vector<std::string> out;
  if (!d.detected) return out;
  // the box's footprint corners and its top, body frame
  const Box& b = d.box;
  const double c = std::cos(b.yaw_rad), s = std::sin(b.yaw_rad);
  double x_lo = 1e300, x_hi = -1e300, y_lo = 1e300, y_hi = -1e300;
  for (double u : {-0.5, 0.5}) {
    for (double v : {-0.5, 0.5}) {
      const double x = b.center_m.x() + c * u * b.size_m.x() - s * v * b.size_m.y();
      const double y = b.center_m.y() + s * u * b.size_m.x() + c * v * b.size_m.y();
      x_lo = std::min(x_lo, x);
      x_hi = std::max(x_hi, x);
      y_lo = std::min(y_lo, y);
      y_hi = std::max(y_hi, y);
    }
  }
  const double top = b.center_m.z() + 0.5 * b.size_m.z();
  auto warn = [&](const char* limit, double value) {
    char line[200];
    std::snprintf(line, sizeof line,
                  "the box reaches the workspace's %s (%.3f m): the object may be cut there; "
                  "widen the workspace (--workspace) to see all of it",
                  limit, value);
    out.push_back(line);
  };
  if (x_lo <= w.x_min_m + margin_m) warn("x_min", w.x_min_m);
  if (x_hi >= w.x_max_m - margin_m) warn("x_max", w.x_max_m);
  if (y_lo <= w.y_min_m + margin_m) warn("y_min", w.y_min_m);
  if (y_hi >= w.y_max_m - margin_m) warn("y_max", w.y_max_m);
  if (top >= w.z_max_m - margin_m) warn("z_max", w.z_max_m);
  return out;
}

void SaveInputCloud(const Cloud& cloud, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw RunError(dir + ": cannot create the directory: " + ec.message());
  SavePcd(cloud, (std::filesystem::path(dir) / "input.pcd").string());
}

void RepeatDetection(int runs, const std::function<Detection()>& detect, Detection* first) {
  // the later runs, each as the first
  std::vector<Detection> later;
  for (int r = 1; r < runs; ++r) {
    later.push_back(detect());
    const Detection& d = later.back();
    if (d.detected != first->detected || d.stages.size() != first->stages.size() ||
        d.box.center_m != first->box.center_m || d.box.size_m != first->box.size_m) {
      throw RunError("perceive --repeat: run " + std::to_string(r + 1) +
                     " detected otherwise than the first");
    }
  }
  first->warm = {};
  if (later.empty()) return;

  // the median of each stage, and of the whole
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t m = v.size() / 2;
    return v.size() % 2 ? v[m] : (v[m - 1] + v[m]) / 2;
  };
  first->warm.runs = static_cast<int>(later.size());
  for (size_t s = 0; s < first->stages.size(); ++s) {
    std::vector<double> ms;
    for (const Detection& d : later) ms.push_back(d.stages[s].ms);
    first->warm.stages.push_back({first->stages[s].name, median(ms), first->stages[s].points_out});
  }
  std::vector<double> total, cpu;
  for (const Detection& d : later) {
    total.push_back(d.total_ms);
    cpu.push_back(d.total_cpu_ms);
  }
  first->warm.total_ms = median(total);
  first->warm.total_cpu_ms = median(cpu);
}

Detection PerceivePcd(const std::string& pcd_file, const std::string& camera_pose,
                      const std::string& workspace, PerceptionParams params,
                      const std::string& save_cloud_dir, PcdPlacement* used, int repeat) {
  // every option first, then the file: bad input writes nothing
  CameraPose pose = camera_pose.empty() ? WeaverD435Pose() : ParseCameraPose(camera_pose);
  if (!workspace.empty()) params.workspace = ParseWorkspace(workspace);
  scenario::ValidatePerceptionParams(params, workspace.empty() ? "perception" : "--workspace",
                                     "");
  Cloud cloud = LoadPcd(pcd_file);

  // detect, then save the input as it was read
  ObstacleDetector detector(params);
  detector.Reserve(cloud);
  const Eigen::Isometry3d body_from_optical = BodyFromOptical(pose);
  Detection detection = detector.Detect(cloud, body_from_optical);
  RepeatDetection(repeat, [&] { return detector.Detect(cloud, body_from_optical); }, &detection);
  detection.warnings = WorkspaceWarnings(detection, params.workspace, params.voxel_leaf_m);
  if (!save_cloud_dir.empty()) SaveInputCloud(cloud, save_cloud_dir);
  if (used) *used = {pose, params.workspace};
  return detection;
}

}  // namespace legi::perception
