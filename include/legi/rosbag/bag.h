// ROS 1 bags of a trial (run --bag), written and read with Debian's rosbag C++ library; this
// header holds none of ROS's, which stay in src/rosbag/bag_writer.cc and bag_info.cc.
//
// Stamps are simulated time from a fixed epoch (kEpochS); frames and topics follow REP 103/105
// and the RealSense ROS driver (docs/bags.md lists them). The bag is written as the trial runs:
// what arrives is buffered and, every flush period of simulated time, appended to the file and
// the file closed again, so the file is a complete, indexed bag between flushes and a trial
// killed in the middle leaves the bag up to its last flush.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "legi/common/depth_image.h"
#include "legi/perception/cloud.h"

namespace legi::rosbag {

// second: the bag's time of simulated time 0 (2026-01-01T00:00:00Z; the same in every bag, so
// that one scenario and seed give the same bag)
inline constexpr uint32_t kEpochS = 1767225600;

// the frames (REP 105; the RealSense driver's for the camera)
inline constexpr const char* kOdomFrame = "odom";
inline constexpr const char* kBaseFrame = "base_link";
inline constexpr const char* kCameraLink = "camera_link";
inline constexpr const char* kCameraDepthFrame = "camera_depth_frame";
inline constexpr const char* kCameraOpticalFrame = "camera_depth_optical_frame";

// one transform of /tf or /tf_static: the child's pose in the parent
struct Transform {
  std::string parent, child;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

// a sensor_msgs/JointState's arrays (an empty one is left out of the message, as ROS allows)
struct JointStates {
  std::vector<std::string> names;
  std::vector<double> position, velocity, effort;
};

// one visualization_msgs/Marker (frame odom unless said)
struct Marker {
  enum class Shape { kCube, kSphere, kSphereList, kLineStrip };
  std::string ns;
  int id = 0;
  Shape shape = Shape::kCube;
  std::string frame = kOdomFrame;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Constant(0.01);  // metre
  std::array<float, 4> rgba = {1, 1, 1, 1};
  std::vector<Eigen::Vector3d> points;  // sphere list and line strip, in the marker's pose
};

// Writes one bag. Every call takes the simulated time it belongs to (second); times never go
// back. Throws legi::InputError naming the file when it cannot be written.
class BagWriter {
 public:
  // flush_every_s: simulated seconds between appends to the file (and closes of it)
  explicit BagWriter(const std::string& path, double flush_every_s = 1.0);
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  // /robot_description (std_msgs/String), latched
  void RobotDescription(double t_s, const std::string& urdf);
  // /tf_static (tf2_msgs/TFMessage), latched
  void StaticTransforms(double t_s, const std::vector<Transform>& transforms);
  // /tf
  void Transforms(double t_s, const std::vector<Transform>& transforms);
  // a sensor_msgs/JointState on `topic`
  void Joints(const std::string& topic, double t_s, const JointStates& joints);
  // a depth frame: /camera/depth/image_rect_raw (16UC1, mm; 0 no depth), its
  // /camera/depth/camera_info, and the cloud from it on /camera/depth/points (PointCloud2,
  // x y z float32, organized as the cloud is, NaN for a pixel without depth), all stamped with
  // the frame's exposure and in the camera's optical frame
  void Depth(const DepthImage& image, const perception::Cloud& cloud);
  // /legipulate/markers (visualization_msgs/MarkerArray)
  void Markers(double t_s, const std::vector<Marker>& markers);
  // /legipulate/events (std_msgs/String; the text a line of JSON)
  void Event(double t_s, const std::string& text);

  // appends what is buffered to the file and closes it; the calls after it open it again
  void Flush();
  // Flush, once; later calls are refused
  void Close();

  const std::string& path() const { return path_; }

 private:
  struct Impl;
  void Due(double t_s);  // flushes when a flush period has passed since the last one
  std::string path_;
  std::unique_ptr<Impl> impl_;
};

// What a bag holds, as `rosbag info` says it. Throws legi::InputError naming the file when it
// is not a readable bag.
struct BagSummary {
  struct Topic {
    std::string name, type;
    uint64_t messages = 0;
    bool latched = false;
  };
  std::string path;
  uint64_t size_bytes = 0;
  uint64_t messages = 0;
  double start_s = 0, end_s = 0;  // ROS time of the first and last message, second
  std::vector<Topic> topics;      // by name
};
BagSummary Summarise(const std::string& path);
// the summary as text, one topic a line
std::string SummaryText(const BagSummary& s);

// The frames of a robot's URDF (read with urdfdom): its fixed joints once, its moving joints
// from joint positions. Throws legi::InputError naming the file.
class UrdfFrames {
 public:
  explicit UrdfFrames(const std::string& urdf_path);
  const std::string& text() const { return text_; }
  // every fixed joint: parent link to child link
  const std::vector<Transform>& fixed() const { return fixed_; }
  // every moving joint named in `names`, at the position of the same index (radian or metre)
  std::vector<Transform> Moving(const std::vector<std::string>& names,
                                const std::vector<double>& positions) const;

 private:
  struct Joint {
    std::string name, parent, child;
    Eigen::Isometry3d origin;
    Eigen::Vector3d axis;
    bool prismatic = false;
  };
  std::string text_;
  std::vector<Transform> fixed_;
  std::vector<Joint> moving_;
};

}  // namespace legi::rosbag
