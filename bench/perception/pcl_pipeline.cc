// The obvious PCL program for what `legipulate perceive --cloud FILE.pcd` does, to time one
// against the other from process start to JSON (tools/bench_perceive.sh): the file read with
// pcl::io::loadPCDFile, then the reference pipeline's PCL stages (ReferenceDetectObstacle) with
// the crop first, as a program on a whole camera frame does: transformPointCloud,
// removeNaNFromPointCloud, PassThrough x, y, z, VoxelGrid, SACSegmentation (perpendicular plane,
// RANSAC) and ExtractIndices, EuclideanClusterExtraction on a KdTree, OctreePointCloudSearch
// radius searches from the centre of the workspace's near edge outwards, and getMinMax3D of the
// chosen cluster. The box and key points are the reference's (the same as perceive's, so that
// the two can be compared); flying pixels are dropped as perceive drops them.
//
//   pcl_pipeline FILE.pcd [--camera-pose "x y z roll pitch yaw"] [--workspace "xmin ... zmax"]
//
// Options as perceive's (the same defaults: Weaver's D435 mount, the default workspace).
// Prints the detection JSON of perceive (docs/records.md), "pipeline": "reference", with
// "aabb_m" (getMinMax3D of the chosen cluster's voxels) and "load_ms" added. Exit code 0 (with
// or without a detection), 2 for a bad option or a file PCL refuses (PCL 1.13 crashes on some
// malformed files instead: tests/fuzz/README.md).
#include <pcl/common/common.h>
#include <pcl/io/pcd_io.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "legi/common/error.h"
#include "legi/perception/perceive.h"
#include "legi/perception/reference_pcl.h"

namespace {

int Run(int argc, char** argv) {
  // options
  std::string file, pose_text, workspace_text;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--camera-pose" || a == "--workspace") && i + 1 < argc) {
      (a == "--camera-pose" ? pose_text : workspace_text) = argv[++i];
    } else if (file.empty() && !a.empty() && a[0] != '-') {
      file = a;
    } else {
      throw legi::InputError(a, "", "usage: pcl_pipeline FILE.pcd [--camera-pose \"x y z roll "
                                    "pitch yaw\"] [--workspace \"xmin xmax ymin ymax zmin zmax\"]");
    }
  }
  if (file.empty()) throw legi::InputError("pcl_pipeline", "", "give a .pcd file");
  legi::perception::CameraPose pose = pose_text.empty()
                                          ? legi::perception::WeaverD435Pose()
                                          : legi::perception::ParseCameraPose(pose_text);
  legi::perception::PerceptionParams params;
  if (!workspace_text.empty()) params.workspace = legi::perception::ParseWorkspace(workspace_text);

  // load
  const auto t0 = std::chrono::steady_clock::now();
  pcl::PointCloud<pcl::PointXYZ> cloud;
  if (pcl::io::loadPCDFile(file, cloud) < 0) {
    throw legi::InputError(file, "", "PCL cannot read it as a .pcd file");
  }
  const double load_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  // detect, and the chosen cluster's axis-aligned box
  legi::perception::Detection d = legi::perception::ReferenceDetectObstacle(
      std::move(cloud), legi::perception::BodyFromOptical(pose), params,
      legi::perception::ReferenceCrop::kBeforeVoxelGrid);
  nlohmann::json j = d.ToJson();
  j["load_ms"] = load_ms;
  j["aabb_m"] = nullptr;
  if (d.detected) {
    pcl::PointCloud<pcl::PointXYZ> object;
    for (const Eigen::Vector3f& q : d.object_points_m) object.emplace_back(q.x(), q.y(), q.z());
    pcl::PointXYZ lo, hi;
    pcl::getMinMax3D(object, lo, hi);
    j["aabb_m"] = {{"min", {lo.x, lo.y, lo.z}}, {"max", {hi.x, hi.y, hi.z}}};
  }
  std::fputs((j.dump(2) + "\n").c_str(), stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const legi::InputError& e) {
    std::fprintf(stderr, "pcl_pipeline: %s\n", e.what());
    return 2;
  }
}
