// Real RGB-D captures (tests/data/real, from PCL's test data): the same code path as simulated
// frames, on holes, flying pixels, noise and floors that are not quite flat.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "legi/perception/cloud.h"
#include "legi/perception/obstacle_detector.h"
#include "legi/perception/perceive.h"
#include "test_util.h"

namespace legi::perception {
namespace {

// The camera pose that a floor plane n . p + d = 0 (optical frame) implies: the camera body
// frame straight above the body origin on the floor, yaw 0.
CameraPose PoseFromFloor(Eigen::Vector3d n, double d) {
  n /= n.norm();
  if (d < 0) n = -n, d = -d;  // n towards the camera
  Eigen::Vector3d up(n.z(), -n.x(), -n.y());  // in the camera body frame
  CameraPose pose;
  pose.z_m = d / 1.0;
  pose.pitch_rad = -std::asin(up.x());
  pose.roll_rad = std::atan2(up.y(), up.z());
  return pose;
}

// raw points of the cloud in the body frame
std::vector<Eigen::Vector3d> BodyPoints(const Cloud& cloud, const Eigen::Isometry3d& t) {
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3f& p : cloud.points) {
    if (Valid(p)) out.push_back(t * p.cast<double>());
  }
  return out;
}

// the q-quantile of v
double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

// The object's extent measured from the raw cloud: points higher than 2 cm above the floor the
// README gives whose footprint lies within the box's grown by `margin_m`, along the box's axes.
struct Extent {
  Eigen::Vector3d size_m;
  Eigen::Vector2d center_m;
  size_t points = 0;
};
Extent MeasureObject(const std::vector<Eigen::Vector3d>& body, const Box& box, double margin_m) {
  Eigen::Vector2d c = box.center_m.head<2>(), f = box.Forward().head<2>(), l = box.Left().head<2>();
  std::vector<double> along, across, up;
  for (const Eigen::Vector3d& p : body) {
    double a = (p.head<2>() - c).dot(f), b = (p.head<2>() - c).dot(l);
    if (p.z() < 0.02 || p.z() > box.size_m.z() + margin_m) continue;
    if (std::abs(a) > box.size_m.x() / 2 + margin_m) continue;
    if (std::abs(b) > box.size_m.y() / 2 + margin_m) continue;
    along.push_back(a);
    across.push_back(b);
    up.push_back(p.z());
  }
  Extent e;
  e.points = up.size();
  if (e.points < 10) return e;
  // 0.5 % trimmed at each end against single flying pixels
  double a0 = Quantile(along, 0.005), a1 = Quantile(along, 0.995);
  double b0 = Quantile(across, 0.005), b1 = Quantile(across, 0.995);
  e.size_m = Eigen::Vector3d(a1 - a0, b1 - b0, Quantile(up, 0.995));
  e.center_m = c + f * (a0 + a1) / 2 + l * (b0 + b1) / 2;
  return e;
}

TEST(RealCapture, MilkCartonSceneReportsAnObjectStandingOnTheFloor) {
  // the README's RANSAC floor: n = (0.005, -0.820, -0.572), d = 0.467 (optical frame)
  CameraPose pose = PoseFromFloor({0.005, -0.820, -0.572}, 0.467);
  EXPECT_NEAR(pose.z_m, 0.467, 0.005);
  EXPECT_NEAR(pose.pitch_rad * 180 / M_PI, 35, 1.0);
  Cloud cloud = LoadPcd(test::RealCapture("milk_cartoon_all_small_clorox.pcd"));
  Eigen::Isometry3d body_from_optical = BodyFromOptical(pose);

  // near objects: 0.4 to 0.9 m ahead of the camera's foot, the floor and 0.4 m above it
  PerceptionParams p;
  p.workspace = ParseWorkspace("0.4 0.9 -0.45 0.45 -0.1 0.4");
  Detection d = DetectObstacle(cloud, body_from_optical, p);
  ASSERT_TRUE(d.detected) << d.failure;

  // the floor is the README's (our body z = 0) and it was removed from the object
  ASSERT_TRUE(d.ground_found);
  EXPECT_GT(d.ground.normal_up.z(), std::cos(2 * M_PI / 180));
  EXPECT_NEAR(d.ground.offset_m, 0.0, 0.01);
  EXPECT_GT(d.ground_inliers, 1000);
  for (const Eigen::Vector3f& q : d.object_points_m) {
    EXPECT_GT(d.ground.Height(q.cast<double>()), p.ground_distance_m * 0.99);
  }

  // a bottle or the carton: 15 to 35 cm tall, at most 20 cm across, standing on the floor
  EXPECT_GT(d.box.size_m.z(), 0.15);
  EXPECT_LT(d.box.size_m.z(), 0.35);
  EXPECT_LT(d.box.size_m.head<2>().maxCoeff(), 0.20);
  EXPECT_NEAR(d.box.center_m.z() - d.box.size_m.z() / 2, 0.0, 0.01);

  // the box matches the object's extent in the raw cloud within 2 cm
  Extent e = MeasureObject(BodyPoints(cloud, body_from_optical), d.box, 0.03);
  ASSERT_GT(e.points, 500u);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(d.box.size_m[a], e.size_m[a], 0.02) << "axis " << a << ", " << e.points << " points";
  }
  EXPECT_LT((d.box.center_m.head<2>() - e.center_m).norm(), 0.02);

  // the reference agrees
  Detection r = ReferenceDetectObstacle(cloud, body_from_optical, p);
  ASSERT_TRUE(r.detected) << r.failure;
  for (int k = 0; k < kNumKeyPoints; ++k) {
    EXPECT_LT((d.key_points_m[k] - r.key_points_m[k]).norm(), 0.005) << "key point " << k + 1;
  }
}

TEST(RealCapture, MugOnAStereoTableWithHolesIsReported) {
  // a third of the pixels are holes
  Cloud cloud = LoadPcd(test::RealCapture("table_scene_mug_stereo_textured.pcd"));
  double valid = static_cast<double>(CountValid(cloud)) / cloud.size();
  EXPECT_LT(valid, 0.75);

  // the table: n = (-0.0162, -0.8377, -0.5459), d = 0.5288, as PCL's cylinder segmentation
  // tutorial fits it on this file (the README's dominant plane is a farther surface, 1.9 m off)
  CameraPose pose = PoseFromFloor({-0.0161854, -0.837724, -0.545855}, 0.528787);
  Eigen::Isometry3d body_from_optical = BodyFromOptical(pose);
  std::vector<Eigen::Vector3d> body = BodyPoints(cloud, body_from_optical);
  size_t on_table = std::count_if(body.begin(), body.end(), [](const Eigen::Vector3d& q) {
    return std::abs(q.z()) < 0.015 && q.x() < 1.0;
  });
  EXPECT_GT(on_table, 50000u);  // the plane is the table's

  PerceptionParams p;
  p.workspace = ParseWorkspace("0.3 1.0 -0.4 0.4 -0.1 0.3");
  Detection d = DetectObstacle(cloud, body_from_optical, p);
  ASSERT_TRUE(d.detected) << d.failure;

  // a mug: about 10 cm tall, 7 to 13 cm across (handle included)
  EXPECT_NEAR(d.box.size_m.z(), 0.10, 0.02);
  EXPECT_GT(d.box.size_m.head<2>().maxCoeff(), 0.07);
  EXPECT_LT(d.box.size_m.head<2>().maxCoeff(), 0.14);
  EXPECT_NEAR(d.ground.offset_m, 0.0, 0.01);

  // and the box matches the mug's points in the raw cloud within 2 cm
  Extent e = MeasureObject(body, d.box, 0.03);
  ASSERT_GT(e.points, 200u);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(d.box.size_m[a], e.size_m[a], 0.02) << "axis " << a << ", " << e.points << " points";
  }
  EXPECT_LT((d.box.center_m.head<2>() - e.center_m).norm(), 0.02);
}

}  // namespace
}  // namespace legi::perception
