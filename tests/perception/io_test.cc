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

// A malformed header class, as a change to a good ascii file, and the key its error names.
struct BadPcd {
  const char* what;
  std::string from, to;
  const char* key;
};

void PrintTo(const BadPcd& b, std::ostream* os) { *os << b.what; }

class MalformedPcd : public ::testing::TestWithParam<BadPcd> {};

// PCL 1.13 reads what follows a header it trusts: these classes (found or suggested by
// fuzz/pcd_fuzz.cc) made it read or write outside its buffers or allocate gigabytes
TEST_P(MalformedPcd, RejectedNamingTheKey) {
  const BadPcd& b = GetParam();
  std::string text =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\n"
      "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n0 0 1\n1 0 1\n";
  size_t at = text.find(b.from);
  ASSERT_NE(at, std::string::npos) << b.from;
  text.replace(at, b.from.size(), b.to);
  std::string dir = TempDir("malformed");
  std::string file = dir + "/bad.pcd";
  std::ofstream(file, std::ios::binary) << text;
  try {
    LoadPcd(file);
    ADD_FAILURE() << b.what << " was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file);
    EXPECT_NE(e.key().find(b.key), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line";
  }
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(
    Pcd, MalformedPcd,
    ::testing::Values(
        BadPcd{"fewer sizes than fields", "SIZE 4 4 4", "SIZE 4 4", "SIZE"},
        BadPcd{"odd size", "SIZE 4 4 4", "SIZE 4 .1 4", "SIZE"},
        BadPcd{"unknown type", "TYPE F F F", "TYPE F F X", "TYPE"},
        BadPcd{"zero count", "COUNT 1 1 1", "COUNT 1 0 1", "COUNT"},
        BadPcd{"huge count", "COUNT 1 1 1", "COUNT 1 1 99999999", "COUNT"},
        BadPcd{"points not width x height", "POINTS 2", "POINTS 3", "POINTS"},
        BadPcd{"negative width", "WIDTH 2", "WIDTH -2", "WIDTH"},
        BadPcd{"unknown data", "DATA ascii", "DATA zip", "DATA"},
        BadPcd{"binary data too short", "DATA ascii", "DATA binary", "DATA"},
        BadPcd{"compressed without sizes", "DATA ascii\n0 0 1\n1 0 1\n",
               "DATA binary_compressed\n\x01", "DATA"},
        BadPcd{"ascii too short for its points",
               "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2",
               "WIDTH 20\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 20", "DATA"},
        BadPcd{"header lines after DATA", "DATA ascii\n", "DATA ascii\nPOINTS 2000000000\n",
               "DATA"},
        BadPcd{"header line given twice", "HEIGHT 1\n", "HEIGHT 1\nHEIGHT 1\n", "HEIGHT"},
        BadPcd{"control character", "FIELDS x y z", "FIELDS x y\x0b z", "line 3"},
        BadPcd{"unknown header line", "VERSION 0.7", "VERSION 0.7\nCOLOUR red", "line 3"},
        BadPcd{"no z", "FIELDS x y z", "FIELDS x y w", "z"},
        BadPcd{"z not a float", "TYPE F F F", "TYPE F F U", "z"}),
    [](const ::testing::TestParamInfo<BadPcd>& i) {
      std::string n = i.param.what;
      for (char& c : n) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
      return n;
    });

TEST(Pcd, CompressedDataThatUnpacksToAnotherSizeIsRejected) {
  // PCL resizes its buffer to the size the data claims, then copies every point into it
  std::string dir = TempDir("unpacked");
  std::string file = dir + "/lie.pcd";
  std::string head =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary_compressed\n";
  std::string raw(24, '\0');  // 2 points x 3 floats, all 0
  std::string packed = std::string(1, static_cast<char>(23)) + raw;  // one LZF literal run
  for (uint32_t unpacked : {24u, 12u}) {
    uint32_t sizes[2] = {static_cast<uint32_t>(packed.size()), unpacked};
    std::ofstream(file, std::ios::binary)
        << head << std::string(reinterpret_cast<const char*>(sizes), sizeof sizes) << packed;
    if (unpacked == 24) {
      EXPECT_EQ(LoadPcd(file).size(), 2u);
    } else {
      try {
        LoadPcd(file);
        ADD_FAILURE() << "accepted 12 unpacked bytes for 24";
      } catch (const InputError& e) {
        EXPECT_EQ(e.key(), "DATA") << e.what();
      }
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(Pcd, DoubleCoordinatesAreRead) {
  // PCL's own conversion left x, y and z of type F 8 at 0 with a warning
  std::string dir = TempDir("double");
  std::string file = dir + "/f8.pcd";
  double xyz[2][3] = {{0.25, -0.5, 1.5}, {1.0, 2.0, NAN}};
  std::ofstream(file, std::ios::binary)
      << "VERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
         "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary\n"
      << std::string(reinterpret_cast<const char*>(xyz), sizeof xyz);
  Cloud c = LoadPcd(file);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_TRUE(c.points[0].isApprox(Eigen::Vector3f(0.25f, -0.5f, 1.5f)));
  EXPECT_FALSE(Valid(c.points[1]));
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
