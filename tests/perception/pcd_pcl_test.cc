// .pcd files read without PCL (LoadPcd) against PCL's own reader and writer: the same points,
// bit for bit, holes where PCL has NaN, in every data format; and what SavePcd writes, PCL reads.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "legi/perception/cloud.h"
#include "test_util.h"

namespace legi::perception {
namespace {

std::string TempDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("legi_pcd_pcl_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

// the same float, NaN matching NaN
bool Same(float a, float b) {
  return (std::isnan(a) && std::isnan(b)) || std::memcmp(&a, &b, sizeof a) == 0;
}

// ours and PCL's reading of `file` hold the same points in the same layout
template <typename Point>
void ExpectReadAsPclReadsIt(const std::string& file) {
  SCOPED_TRACE(file);
  pcl::PointCloud<Point> theirs;
  ASSERT_EQ(pcl::io::loadPCDFile(file, theirs), 0);
  Cloud ours = LoadPcd(file);
  ASSERT_EQ(ours.width, static_cast<int>(theirs.width));
  ASSERT_EQ(ours.height, static_cast<int>(theirs.height));
  ASSERT_EQ(ours.size(), theirs.size());
  size_t differ = 0, holes = 0;
  for (size_t i = 0; i < ours.size(); ++i) {
    const Eigen::Vector3f& p = ours.points[i];
    const Point& q = theirs[i];
    differ += !(Same(p.x(), q.x) && Same(p.y(), q.y) && Same(p.z(), q.z));
    holes += !Valid(p);
  }
  EXPECT_EQ(differ, 0u) << "of " << ours.size() << " points";
  if (!theirs.is_dense) {
    EXPECT_GT(holes, 0u);
  }
}

TEST(PcdAgainstPcl, RealCapturesReadAsPclReadsThem) {
  for (const char* f : {"milk_cartoon_all_small_clorox.pcd", "table_scene_mug_stereo_textured.pcd"}) {
    ExpectReadAsPclReadsIt<pcl::PointXYZ>(test::RealCapture(f));
  }
}

// an organized 5 x 3 cloud with more fields than x y z (x after some of them), one hole
pcl::PointCloud<pcl::PointXYZRGBNormal> SmallCloud() {
  pcl::PointCloud<pcl::PointXYZRGBNormal> c(5, 3);
  for (size_t i = 0; i < c.size(); ++i) {
    pcl::PointXYZRGBNormal& p = c[i];
    p.x = 0.1f * i - 0.7f;
    p.y = -0.013f * i * i;
    p.z = 1.0f + 1.0f / (i + 3);
    p.r = static_cast<uint8_t>(i * 10);
    p.normal_x = 1.0f / (i + 1);
    p.curvature = static_cast<float>(i);
  }
  c[7].x = c[7].y = c[7].z = std::numeric_limits<float>::quiet_NaN();
  c.is_dense = false;
  return c;
}

TEST(PcdAgainstPcl, EveryFormatPclWritesReadsAsPclReadsIt) {
  std::string dir = TempDir("formats");
  pcl::PointCloud<pcl::PointXYZRGBNormal> c = SmallCloud();
  ASSERT_EQ(pcl::io::savePCDFileASCII(dir + "/ascii.pcd", c), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinary(dir + "/binary.pcd", c), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(dir + "/compressed.pcd", c), 0);
  for (const char* f : {"ascii.pcd", "binary.pcd", "compressed.pcd"}) {
    ExpectReadAsPclReadsIt<pcl::PointXYZRGBNormal>(dir + "/" + f);
    Cloud ours = LoadPcd(dir + "/" + f);
    EXPECT_NEAR(ours.points[3].x(), c[3].x, 1e-6) << f;
    EXPECT_FALSE(Valid(ours.points[7])) << f;
  }
  std::filesystem::remove_all(dir);
}

TEST(PcdAgainstPcl, WhatSavePcdWritesPclReadsBack) {
  std::string dir = TempDir("save");
  // a real capture (long runs of holes and smooth rows: the compressor's matches) and a cloud of
  // one row
  Cloud real = LoadPcd(test::RealCapture("milk_cartoon_all_small_clorox.pcd"));
  Cloud row;
  row.width = 4;
  row.height = 1;
  row.points = {{1, 2, 3}, Eigen::Vector3f::Constant(NAN), {1, 2, 3}, {-4, 5.5f, 1e-3f}};
  for (const Cloud* c : {&real, &row}) {
    const std::string file = dir + "/saved.pcd";
    SavePcd(*c, file);
    pcl::PointCloud<pcl::PointXYZ> theirs;
    ASSERT_EQ(pcl::io::loadPCDFile(file, theirs), 0);
    ASSERT_EQ(theirs.width, static_cast<uint32_t>(c->width));
    ASSERT_EQ(theirs.height, static_cast<uint32_t>(c->height));
    ASSERT_EQ(theirs.size(), c->size());
    size_t differ = 0;
    for (size_t i = 0; i < c->size(); ++i) {
      const Eigen::Vector3f& p = c->points[i];
      differ += !(Same(p.x(), theirs[i].x) && Same(p.y(), theirs[i].y) && Same(p.z(), theirs[i].z));
    }
    EXPECT_EQ(differ, 0u);
    ExpectReadAsPclReadsIt<pcl::PointXYZ>(file);
  }
  // compressed: the capture's file is smaller than its raw floats
  SavePcd(real, dir + "/real.pcd");
  EXPECT_LT(std::filesystem::file_size(dir + "/real.pcd"), real.size() * 12 * 3 / 4);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace legi::perception
