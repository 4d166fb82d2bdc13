// Clouds: depth back-projection, .pcd reading and writing, camera poses and workspaces.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "legi/common/error.h"
#include "legi/perception/cloud.h"
#include "legi/perception/perceive.h"
#include "legi/perception/synthetic_scene.h"
#include "test_util.h"

namespace legi::perception {
namespace {

std::string TempDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("legi_perception_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

TEST(Cloud, DepthBackProjectsAlongThePixelRay) {
  DepthImage img;
  img.intrinsics = PinholeIntrinsics(5, 3, 58);
  img.depth_m.assign(15, 0.0f);
  img.depth_m[1 * 5 + 2] = 1.0f;  // principal point (2, 1)
  img.depth_m[0 * 5 + 4] = 2.0f;  // top right
  Cloud c = CloudFromDepth(img);
  ASSERT_EQ(c.width, 5);
  ASSERT_EQ(c.height, 3);
  EXPECT_EQ(CountValid(c), 2u);
  EXPECT_TRUE(c.points[1 * 5 + 2].isApprox(Eigen::Vector3f(0, 0, 1)));
  const Intrinsics& k = img.intrinsics;
  EXPECT_NEAR(c.points[4].x(), (4 - k.cx) / k.fx * 2, 1e-6);
  EXPECT_NEAR(c.points[4].y(), (0 - k.cy) / k.fy * 2, 1e-6);
  EXPECT_LT(c.points[4].y(), 0);  // top row: y up is negative in the optical frame
  EXPECT_FALSE(Valid(c.points[0]));
}

TEST(Pcd, ReadsARealBinaryCompressedCapture) {
  Cloud c = LoadPcd(test::RealCapture("milk_cartoon_all_small_clorox.pcd"));
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  ASSERT_EQ(c.size(), 640u * 480u);
  size_t valid = CountValid(c);
  EXPECT_GT(valid, 100000u);
  EXPECT_LT(valid, c.size());  // it has holes, and they are NaN
}

TEST(Pcd, MissingOrMalformedFileIsAnInputErrorNamingIt) {
  std::string dir = TempDir("bad");
  std::string missing = dir + "/nope.pcd";
  try {
    LoadPcd(missing);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), missing);
  }
  std::string garbage = dir + "/garbage.pcd";
  std::ofstream(garbage) << "this is not a point cloud\n1 2 3\n";
  try {
    LoadPcd(garbage);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), garbage);
  }
  std::string no_xyz = dir + "/no_xyz.pcd";
  std::ofstream(no_xyz) << "VERSION 0.7\nFIELDS a b\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 1\n"
                           "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2\n";
  EXPECT_THROW(LoadPcd(no_xyz), InputError);
  std::filesystem::remove_all(dir);
}

TEST(Pcd, SavedCloudReadsBackWithItsHoles) {
  std::string dir = TempDir("save");
  Cloud c;
  c.width = 2;
  c.height = 2;
  c.points = {{0.1f, 0.2f, 0.3f}, Eigen::Vector3f::Constant(NAN), {-1, 2, 3}, {4, 5, 6.5f}};
  SaveInputCloud(c, dir + "/sub");
  Cloud back = LoadPcd(dir + "/sub/input.pcd");
  ASSERT_EQ(back.width, 2);
  ASSERT_EQ(back.height, 2);
  EXPECT_FALSE(Valid(back.points[1]));
  EXPECT_TRUE(back.points[0].isApprox(c.points[0]));
  EXPECT_TRUE(back.points[3].isApprox(c.points[3]));
  std::filesystem::remove_all(dir);
}

TEST(CameraPose, Rep103ToOpticalAxes) {
  // level camera at the origin: optical z = body x, x = -body y, y = -body z
  Eigen::Isometry3d t = BodyFromOptical(ParseCameraPose("0 0 0 0 0 0"));
  EXPECT_TRUE(t.linear().col(2).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(t.linear().col(0).isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(t.linear().col(1).isApprox(-Eigen::Vector3d::UnitZ()));

  // Weaver's d435: MJCF xyaxes="0 -1 0 0.866025 0 0.5" (MuJoCo cameras look along their -z)
  Eigen::Isometry3d w = BodyFromOptical(ParseCameraPose("0.19 0 0.2 0 60 0"));
  Eigen::Vector3d mj_x(0, -1, 0), mj_y(0.866025, 0, 0.5);
  Eigen::Vector3d mj_z = mj_x.cross(mj_y);
  EXPECT_TRUE(w.linear().col(0).isApprox(mj_x, 1e-5));
  EXPECT_TRUE(w.linear().col(1).isApprox(-mj_y, 1e-5));
  EXPECT_TRUE(w.linear().col(2).isApprox(-mj_z, 1e-5));
  EXPECT_TRUE(w.translation().isApprox(Eigen::Vector3d(0.19, 0, 0.2)));
  EXPECT_TRUE(w.isApprox(WeaverBodyFromOptical()));

  // yaw 90 deg turns the view to the left (+y)
  Eigen::Isometry3d l = BodyFromOptical(ParseCameraPose("0 0 0 0 0 90"));
  EXPECT_TRUE(l.linear().col(2).isApprox(Eigen::Vector3d::UnitY()));
}

TEST(CameraPose, BadOptionTextIsAnInputErrorNamingTheOption) {
  for (const char* bad : {"1 2 3", "1 2 3 4 5 6 7", "1 2 3 4 5 x", "nan 0 0 0 0 0", ""}) {
    try {
      ParseCameraPose(bad);
      FAIL() << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "--camera-pose") << bad;
    }
  }
  EXPECT_THROW(ParseWorkspace("0.5 0.2 -1 1 -1 1"), InputError);
  Workspace w = ParseWorkspace("0.1 0.5 -0.2 0.2 -0.3 0.1");
  EXPECT_DOUBLE_EQ(w.x_max_m, 0.5);
  EXPECT_DOUBLE_EQ(w.z_min_m, -0.3);
}

TEST(Perceive, PcdEntryPointDetectsAndSavesTheInput) {
  std::string dir = TempDir("perceive_ok");
  std::string file = test::RealCapture("milk_cartoon_all_small_clorox.pcd");
  Detection d = PerceivePcd(file, "0 0 0.467 -0.35 34.9 0", "0.4 0.9 -0.45 0.45 -0.1 0.4", {},
                            dir + "/cloud");
  EXPECT_TRUE(d.detected) << d.failure;
  Cloud saved = LoadPcd(dir + "/cloud/input.pcd");
  Cloud original = LoadPcd(file);
  EXPECT_EQ(saved.size(), original.size());
  EXPECT_EQ(CountValid(saved), CountValid(original));
  EXPECT_EQ(d.ToJson()["key_points_m"].size(), 5u);

  // the default pose (Weaver's d435) does not see this capture's floor where it expects it
  Detection weaver = PerceivePcd(file, "", "", {});
  EXPECT_NE(weaver.ToJson()["detected"].get<bool>(), true);
  std::filesystem::remove_all(dir);
}

TEST(Perceive, BadOptionWritesNothing) {
  std::string dir = TempDir("perceive");
  std::string out = dir + "/cloud";
  EXPECT_THROW(PerceivePcd(test::RealCapture("milk_cartoon_all_small_clorox.pcd"), "0 0 1", "",
                           {}, out),
               InputError);
  EXPECT_THROW(PerceivePcd(dir + "/missing.pcd", "", "", {}, out), InputError);
  EXPECT_FALSE(std::filesystem::exists(out));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace legi::perception
