// The fast pipeline: the paper's stages on plain arrays, without PCL copies. The stages are in
// passthrough.cc, voxel_grid.cc, ground_ransac.cc and clusters.cc (fast_stages.h); the box and
// key points, shared with the reference pipeline, in stages.cc.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "fast_stages.h"
#include "legi/perception/obstacle_detector.h"
#include "stages.h"

namespace legi::perception {
namespace {

using internal::StageLog;

// the parameters, checked before any stage is set up with them
PerceptionParams Validated(const PerceptionParams& p) {
  scenario::ValidatePerceptionParams(p, "perception parameters", "");
  return p;
}

}  // namespace

struct ObstacleDetector::Impl {
  explicit Impl(const PerceptionParams& params)
      : p(Validated(params)), passthrough(p), grid(p), ground(p), clusters(p) {}

  PerceptionParams p;  // the stages keep a reference to it
  internal::Passthrough passthrough;
  internal::VoxelGrid grid;
  internal::GroundRansac ground;
  internal::Clusters clusters;
  std::vector<int32_t> label;  // per voxel: ground, not yet clustered, or its cluster
  std::vector<Capsule> self;   // the robot's own links (SetSelf)

  // the passthrough's points that lie within a link of the robot's, dropped; how many
  size_t ExcludeSelf() {
    internal::CroppedPoints& c = passthrough.points();
    size_t kept = 0;
    for (size_t i = 0; i < c.n; ++i) {
      const Eigen::Vector3f p(c.x[i], c.y[i], c.z[i]);
      bool robot = false;
      for (const Capsule& k : self) {
        const Eigen::Vector3f ab = k.b - k.a;
        const float t = std::clamp((p - k.a).dot(ab) / std::max(ab.squaredNorm(), 1e-12f), 0.0f,
                                   1.0f);
        if ((k.a + t * ab - p).squaredNorm() <= k.radius_m * k.radius_m) {
          robot = true;
          break;
        }
      }
      if (robot) continue;
      c.x[kept] = c.x[i];
      c.y[kept] = c.y[i];
      c.z[kept] = c.z[i];
      c.cell[kept] = c.cell[i];
      ++kept;
    }
    const size_t dropped = c.n - kept;
    c.n = kept;
    return dropped;
  }

  // the robot's own points out (when it said where it is), then the stages after them
  void RunAfterPassthrough(Detection& d, StageLog& log) {
    if (!self.empty()) {
      d.self_points_dropped = static_cast<int>(ExcludeSelf());
      if (!log.End("self_filter", passthrough.size(),
                   "every point in the workspace is the robot's own")) {
        return;
      }
    }
    Run(d, log);
  }

  // the stages after the passthrough; the grid is left clean for the next frame
  void Run(Detection& d, StageLog& log) {
    d.pipeline = "legi";
    if (!grid.fits()) {
      log.End("voxel_grid", 0, "workspace needs more than 16M voxels; crop it or grow the leaf");
      return;
    }
    grid.Voxelize(&passthrough.points());
    RunOnVoxels(d, log);
    grid.Clear();
  }

  void RunOnVoxels(Detection& d, StageLog& log) {
    const std::vector<Eigen::Vector3f>& voxels = grid.voxels();
    if (!log.End("voxel_grid", voxels.size(), "no voxel")) return;

    // ground plane
    if (!ground.Fit(voxels, &label, &d)) {
      std::string why = d.failure.empty() ? "fewer than 3 voxels" : d.failure;
      log.End("ground_ransac", 0, why);
      return;
    }
    size_t above = voxels.size() - d.ground_inliers;
    if (!log.End("ground_ransac", above, "every voxel lies on the ground plane: nothing in front")) {
      return;
    }

    // clusters, and the ones an obstacle can be (their counts in d before the stage's reason)
    const size_t kept_voxels = clusters.Find(grid, &label, &d);
    if (!log.End("euclidean_clusters", kept_voxels, internal::NoClusterWhy(d, p))) return;

    // radius searches outwards from the centre of the near edge
    int chosen = clusters.Search(voxels, label, &d);
    const std::vector<internal::Clusters::Info>& found = clusters.found();
    if (!log.End("radius_search", chosen >= 0 ? static_cast<size_t>(found[chosen].size) : 0,
                 "no kept cluster within any search location")) {
      return;
    }

    // box and key points
    std::vector<Eigen::Vector3f> object;
    std::vector<int> counts;
    object.reserve(found[chosen].size);
    counts.reserve(found[chosen].size);
    for (size_t i = 0; i < voxels.size(); ++i) {
      if (label[i] == chosen) {
        object.push_back(voxels[i]);
        counts.push_back(grid.points_in(i));
      }
    }
    internal::FinishDetection(object, counts, p.cluster_fringe_fraction, &log, &d);
  }
};

ObstacleDetector::ObstacleDetector(const PerceptionParams& params)
    : impl_(std::make_unique<Impl>(params)) {}

ObstacleDetector::~ObstacleDetector() = default;

const PerceptionParams& ObstacleDetector::params() const { return impl_->p; }

void ObstacleDetector::Reserve(const Intrinsics& intrinsics) {
  impl_->passthrough.Reserve(intrinsics);
}

void ObstacleDetector::Reserve(const Cloud& like) { impl_->passthrough.Reserve(like); }

namespace {
// metre: a pixel beside the object this much nearer the camera than the object's voxel is
// something in front of it (a leg of the robot's, another object), well above the depth noise
constexpr double kOccluderNearerM = 0.03;

// Detection::cut_*: the chosen cluster's voxels projected into the image (the frame's intrinsics
// and camera pose), each with its voxel's width in pixels at its depth. Looking out from a voxel
// on one side, past its width, the first pixel with a depth tells: none before the image's edge
// (the edge, or the invalid band a stereo camera has along it: the D435's left), or one nearer
// the camera (something in front) is a side the object may go on beyond, unseen; one farther
// (the floor behind it) is its seen edge. Holes between (a stereo shadow) are looked past.
void FindCutByTheView(const DepthImage& depth, double leaf_m, Detection* d) {
  const Intrinsics& k = depth.intrinsics;
  const Eigen::Isometry3d optical_from_body = depth.body_from_optical.inverse();
  auto hidden = [&](double u, double v, int step_u, int step_v, double z) {
    int iu = static_cast<int>(std::lround(u)), iv = static_cast<int>(std::lround(v));
    for (; iu >= 0 && iv >= 0 && iu < k.width && iv < k.height; iu += step_u, iv += step_v) {
      const float at = depth.at(iu, iv);
      if (at > 0) return at < z - kOccluderNearerM;
    }
    return true;  // no depth up to the edge
  };
  for (const Eigen::Vector3f& p : d->object_points_m) {
    const Eigen::Vector3d c = optical_from_body * p.cast<double>();
    if (!(c.z() > 0)) continue;
    const double u = k.fx * c.x() / c.z() + k.cx, v = k.fy * c.y() / c.z() + k.cy;
    const double du = k.fx * leaf_m / c.z(), dv = k.fy * leaf_m / c.z();
    // optical x is right in the image: the body's -y
    d->cut_left = d->cut_left || hidden(u - du - 2, v, -1, 0, c.z());
    d->cut_right = d->cut_right || hidden(u + du + 2, v, 1, 0, c.z());
    d->cut_top = d->cut_top || hidden(u, v - dv - 2, 0, -1, c.z());
  }
}
}  // namespace

Detection ObstacleDetector::Detect(const DepthImage& depth) {
  Detection d;
  StageLog log(&d);

  // input: valid pixels
  size_t valid = 0;
  const float big = std::numeric_limits<float>::max();
  for (float z : depth.depth_m) valid += (z > 0.0f) & (z <= big);
  if (!log.End("input", valid, "no valid depth pixel")) return d;

  // passthrough while back-projecting
  impl_->passthrough.CropDepth(depth);
  d.edge_pixels_dropped = impl_->passthrough.edge_dropped();
  if (!log.End("passthrough", impl_->passthrough.size(), "no point inside the workspace")) return d;
  impl_->RunAfterPassthrough(d, log);
  if (d.detected) FindCutByTheView(depth, impl_->p.voxel_leaf_m, &d);
  return d;
}

Detection ObstacleDetector::Detect(const Cloud& optical,
                                   const Eigen::Isometry3d& body_from_optical) {
  Detection d;
  StageLog log(&d);

  // input: valid points
  if (!log.End("input", CountValid(optical), "no valid point in the cloud")) return d;

  // passthrough while transforming
  impl_->passthrough.CropCloud(optical, body_from_optical);
  d.edge_pixels_dropped = impl_->passthrough.edge_dropped();
  if (!log.End("passthrough", impl_->passthrough.size(), "no point inside the workspace")) return d;
  impl_->RunAfterPassthrough(d, log);
  return d;
}

void ObstacleDetector::SetSelf(std::vector<Capsule> links) { impl_->self = std::move(links); }

Detection DetectObstacle(const DepthImage& depth, const PerceptionParams& params) {
  ObstacleDetector detector(params);
  return detector.Detect(depth);
}

Detection DetectObstacle(const Cloud& optical, const Eigen::Isometry3d& body_from_optical,
                         const PerceptionParams& params) {
  ObstacleDetector detector(params);
  return detector.Detect(optical, body_from_optical);
}

}  // namespace legi::perception
