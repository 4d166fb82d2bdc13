// BagWriter (legi/rosbag/bag.h): the messages built with ROS's own types and written with
// rosbag::Bag, buffered between flushes. One of the two files that include ROS's headers.
#include <ros/time.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/PointField.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>

#include "legi/common/error.h"
#include "legi/rosbag/bag.h"

namespace legi::rosbag {
namespace {

// simulated time to the bag's time: the epoch plus whole nanoseconds
ros::Time Stamp(double t_s) {
  const int64_t ns = std::llround(t_s * 1e9);
  return ros::Time(kEpochS + static_cast<uint32_t>(ns / 1000000000),
                   static_cast<uint32_t>(ns % 1000000000));
}

// the connection header of a latched topic (rosbag writes a given header as it is, so it
// carries the type's own fields too)
template <class T>
boost::shared_ptr<ros::M_string> Latched() {
  auto h = boost::make_shared<ros::M_string>();
  (*h)["callerid"] = "/legipulate";
  (*h)["latching"] = "1";
  (*h)["type"] = ros::message_traits::datatype<T>();
  (*h)["md5sum"] = ros::message_traits::md5sum<T>();
  (*h)["message_definition"] = ros::message_traits::definition<T>();
  return h;
}

geometry_msgs::Transform ToTransform(const Eigen::Isometry3d& pose) {
  geometry_msgs::Transform t;
  const Eigen::Vector3d p = pose.translation();
  const Eigen::Quaterniond q(pose.rotation());
  t.translation.x = p.x();
  t.translation.y = p.y();
  t.translation.z = p.z();
  t.rotation.x = q.x();
  t.rotation.y = q.y();
  t.rotation.z = q.z();
  t.rotation.w = q.w();
  return t;
}

tf2_msgs::TFMessage ToTf(double t_s, const std::vector<Transform>& transforms) {
  tf2_msgs::TFMessage m;
  for (const Transform& t : transforms) {
    geometry_msgs::TransformStamped s;
    s.header.stamp = Stamp(t_s);
    s.header.frame_id = t.parent;
    s.child_frame_id = t.child;
    s.transform = ToTransform(t.pose);
    m.transforms.push_back(s);
  }
  return m;
}

sensor_msgs::Image DepthImageMsg(const DepthImage& image) {
  sensor_msgs::Image m;
  m.header.stamp = Stamp(image.stamp_s);
  m.header.frame_id = kCameraOpticalFrame;
  m.height = image.intrinsics.height;
  m.width = image.intrinsics.width;
  m.encoding = "16UC1";  // millimetre, 0: no depth (the RealSense driver's)
  m.is_bigendian = 0;
  m.step = m.width * 2;
  m.data.resize(static_cast<size_t>(m.step) * m.height);
  for (size_t i = 0; i < image.depth_m.size(); ++i) {
    const float d = image.depth_m[i];
    const uint16_t mm = std::isfinite(d) && d > 0
                            ? static_cast<uint16_t>(std::min(65535L, std::lround(d * 1000.0)))
                            : 0;
    m.data[2 * i] = static_cast<uint8_t>(mm & 0xff);
    m.data[2 * i + 1] = static_cast<uint8_t>(mm >> 8);
  }
  return m;
}

sensor_msgs::CameraInfo CameraInfoMsg(const DepthImage& image) {
  const Intrinsics& k = image.intrinsics;
  sensor_msgs::CameraInfo m;
  m.header.stamp = Stamp(image.stamp_s);
  m.header.frame_id = kCameraOpticalFrame;
  m.height = k.height;
  m.width = k.width;
  m.distortion_model = "plumb_bob";  // no distortion: a rendered image
  m.D = {0, 0, 0, 0, 0};
  m.K = {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1};
  m.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  m.P = {k.fx, 0, k.cx, 0, 0, k.fy, k.cy, 0, 0, 0, 1, 0};
  return m;
}

sensor_msgs::PointCloud2 CloudMsg(double stamp_s, const perception::Cloud& cloud) {
  sensor_msgs::PointCloud2 m;
  m.header.stamp = Stamp(stamp_s);
  m.header.frame_id = kCameraOpticalFrame;
  m.height = cloud.organized() ? cloud.height : 1;
  m.width = cloud.organized() ? cloud.width : static_cast<uint32_t>(cloud.size());
  const char* names[] = {"x", "y", "z"};
  for (uint32_t i = 0; i < 3; ++i) {
    sensor_msgs::PointField f;
    f.name = names[i];
    f.offset = 4 * i;
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    m.fields.push_back(f);
  }
  m.is_bigendian = false;
  m.point_step = 12;
  m.row_step = m.point_step * m.width;
  m.data.resize(12 * cloud.size());
  bool dense = true;
  for (size_t i = 0; i < cloud.size(); ++i) {
    std::memcpy(&m.data[12 * i], cloud.points[i].data(), 12);
    dense = dense && perception::Valid(cloud.points[i]);
  }
  m.is_dense = dense;
  return m;
}

visualization_msgs::Marker MarkerMsg(double t_s, const Marker& k) {
  visualization_msgs::Marker m;
  m.header.stamp = Stamp(t_s);
  m.header.frame_id = k.frame;
  m.ns = k.ns;
  m.id = k.id;
  switch (k.shape) {
    case Marker::Shape::kCube: m.type = visualization_msgs::Marker::CUBE; break;
    case Marker::Shape::kSphere: m.type = visualization_msgs::Marker::SPHERE; break;
    case Marker::Shape::kSphereList: m.type = visualization_msgs::Marker::SPHERE_LIST; break;
    case Marker::Shape::kLineStrip: m.type = visualization_msgs::Marker::LINE_STRIP; break;
  }
  m.action = visualization_msgs::Marker::ADD;
  const geometry_msgs::Transform t = ToTransform(k.pose);
  m.pose.position.x = t.translation.x;
  m.pose.position.y = t.translation.y;
  m.pose.position.z = t.translation.z;
  m.pose.orientation = t.rotation;
  m.scale.x = k.scale.x();
  m.scale.y = k.scale.y();
  m.scale.z = k.scale.z();
  m.color.r = k.rgba[0];
  m.color.g = k.rgba[1];
  m.color.b = k.rgba[2];
  m.color.a = k.rgba[3];
  for (const Eigen::Vector3d& p : k.points) {
    geometry_msgs::Point q;
    q.x = p.x();
    q.y = p.y();
    q.z = p.z();
    m.points.push_back(q);
  }
  return m;
}

}  // namespace

struct BagWriter::Impl {
  double flush_every_s = 1;
  double last_flush_s = 0;
  bool closed = false;
  // the messages since the last flush, each a write into the open bag
  std::vector<std::function<void(::rosbag::Bag&)>> pending;

  template <class T>
  void Add(const std::string& topic, double t_s, T msg, bool latched = false) {
    pending.push_back([topic, t_s, msg = std::move(msg), latched](::rosbag::Bag& bag) {
      if (latched) {
        bag.write(topic, Stamp(t_s), msg, Latched<T>());
      } else {
        bag.write(topic, Stamp(t_s), msg);
      }
    });
  }
};

BagWriter::BagWriter(const std::string& path, double flush_every_s)
    : path_(path), impl_(std::make_unique<Impl>()) {
  impl_->flush_every_s = flush_every_s;
  ros::Time::init();
  // the file now, an empty bag, so that a path that cannot be written is refused at once
  std::error_code ec;
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  try {
    ::rosbag::Bag bag(path, ::rosbag::bagmode::Write);
    bag.close();
  } catch (const ::rosbag::BagException& e) {
    throw InputError(path, "", std::string("cannot write the bag: ") + e.what());
  }
}

BagWriter::~BagWriter() {
  try {
    Close();
  } catch (const std::exception&) {
    // a destructor does not throw; Close() said it where it was called
  }
}

void BagWriter::Due(double t_s) {
  if (impl_->closed) throw RunError(path_ + ": the bag is closed");
  if (t_s >= impl_->last_flush_s + impl_->flush_every_s) {
    Flush();
    impl_->last_flush_s = t_s;
  }
}

void BagWriter::RobotDescription(double t_s, const std::string& urdf) {
  Due(t_s);
  std_msgs::String m;
  m.data = urdf;
  impl_->Add("/robot_description", t_s, m, true);
}

void BagWriter::StaticTransforms(double t_s, const std::vector<Transform>& transforms) {
  Due(t_s);
  impl_->Add("/tf_static", t_s, ToTf(t_s, transforms), true);
}

void BagWriter::Transforms(double t_s, const std::vector<Transform>& transforms) {
  Due(t_s);
  impl_->Add("/tf", t_s, ToTf(t_s, transforms));
}

void BagWriter::Joints(const std::string& topic, double t_s, const JointStates& joints) {
  Due(t_s);
  sensor_msgs::JointState m;
  m.header.stamp = Stamp(t_s);
  m.name = joints.names;
  m.position = joints.position;
  m.velocity = joints.velocity;
  m.effort = joints.effort;
  impl_->Add(topic, t_s, std::move(m));
}

void BagWriter::Depth(const DepthImage& image, const perception::Cloud& cloud) {
  Due(image.stamp_s);
  impl_->Add("/camera/depth/image_rect_raw", image.stamp_s, DepthImageMsg(image));
  impl_->Add("/camera/depth/camera_info", image.stamp_s, CameraInfoMsg(image));
  impl_->Add("/camera/depth/points", image.stamp_s, CloudMsg(image.stamp_s, cloud));
}

void BagWriter::Markers(double t_s, const std::vector<Marker>& markers) {
  Due(t_s);
  visualization_msgs::MarkerArray m;
  for (const Marker& k : markers) m.markers.push_back(MarkerMsg(t_s, k));
  impl_->Add("/legipulate/markers", t_s, std::move(m));
}

void BagWriter::Event(double t_s, const std::string& text) {
  Due(t_s);
  std_msgs::String m;
  m.data = text;
  impl_->Add("/legipulate/events", t_s, std::move(m));
}

void BagWriter::Flush() {
  if (impl_->closed) throw RunError(path_ + ": the bag is closed");
  if (impl_->pending.empty()) return;
  // rosbag keeps the index at the end of the file and writes it on close: appending opens the
  // bag again (it cuts the index off), writes, and closes (a new index)
  try {
    ::rosbag::Bag bag(path_, ::rosbag::bagmode::Append);
    for (auto& write : impl_->pending) write(bag);
    bag.close();
  } catch (const ::rosbag::BagException& e) {
    throw RunError(path_ + ": writing the bag: " + e.what());
  }
  impl_->pending.clear();
}

void BagWriter::Close() {
  if (impl_->closed) return;
  Flush();
  impl_->closed = true;
}

}  // namespace legi::rosbag
