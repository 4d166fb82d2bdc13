// .pcd reading and writing through PCL's io module.
#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <filesystem>
#include <limits>

#include "legi/common/error.h"
#include "legi/perception/cloud.h"

namespace legi::perception {
namespace {

// PCL prints its own errors; the caller reports ours, in one line
class QuietPcl {
 public:
  QuietPcl() : level_(pcl::console::getVerbosityLevel()) {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  }
  ~QuietPcl() { pcl::console::setVerbosityLevel(level_); }

 private:
  pcl::console::VERBOSITY_LEVEL level_;
};

}  // namespace

Cloud LoadPcd(const std::string& path) {
  // the file must exist and parse
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "", "no such file");
  pcl::PCLPointCloud2 blob;
  {
    QuietPcl quiet;
    pcl::PCDReader reader;

    // the header first: PCL 1.13's read() crashes on some files that are not .pcd at all
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int version = 0, data_type = -1;
    unsigned int data_idx = 0;
    pcl::PCLPointCloud2 header;
    int rc = -1;
    try {
      rc = reader.readHeader(path, header, origin, orientation, version, data_type, data_idx);
    } catch (const std::exception& e) {
      throw InputError(path, "", std::string("not a .pcd file: ") + e.what());
    }
    if (rc < 0 || header.fields.empty() || data_type < 0 || data_type > 2) {
      throw InputError(path, "", "not a .pcd file (no valid header)");
    }
    if (static_cast<size_t>(header.width) * header.height == 0) {
      throw InputError(path, "", "the .pcd file holds no points");
    }

    // then the data
    try {
      rc = reader.read(path, blob);
    } catch (const std::exception& e) {
      throw InputError(path, "", std::string("not a readable .pcd file: ") + e.what());
    }
    if (rc < 0) throw InputError(path, "", "not a readable .pcd file");
  }

  // it must have x, y and z
  for (const char* field : {"x", "y", "z"}) {
    if (pcl::getFieldIndex(blob, field) < 0) {
      throw InputError(path, field, "the .pcd file has no such field");
    }
  }
  pcl::PointCloud<pcl::PointXYZ> pcl_cloud;
  pcl::fromPCLPointCloud2(blob, pcl_cloud);
  if (pcl_cloud.empty()) throw InputError(path, "", "the .pcd file holds no points");

  // copy, organization and holes kept
  Cloud cloud;
  cloud.width = static_cast<int>(pcl_cloud.width);
  cloud.height = static_cast<int>(pcl_cloud.height);
  cloud.points.reserve(pcl_cloud.size());
  for (const pcl::PointXYZ& p : pcl_cloud.points) cloud.points.emplace_back(p.x, p.y, p.z);
  return cloud;
}

void SavePcd(const Cloud& cloud, const std::string& path) {
  // copy into PCL's type, honest about holes
  pcl::PointCloud<pcl::PointXYZ> pcl_cloud;
  bool organized = cloud.height > 1 &&
                   static_cast<size_t>(cloud.width) * cloud.height == cloud.points.size();
  pcl_cloud.width = organized ? cloud.width : static_cast<uint32_t>(cloud.points.size());
  pcl_cloud.height = organized ? cloud.height : 1;
  pcl_cloud.points.reserve(cloud.points.size());
  for (const Eigen::Vector3f& p : cloud.points) pcl_cloud.points.emplace_back(p.x(), p.y(), p.z());
  pcl_cloud.is_dense = CountValid(cloud) == cloud.points.size();

  // write compressed
  QuietPcl quiet;
  if (pcl_cloud.empty() || pcl::io::savePCDFileBinaryCompressed(path, pcl_cloud) < 0) {
    if (pcl_cloud.empty()) throw RunError(path + ": cannot write an empty cloud");
    throw RunError(path + ": cannot write the .pcd file");
  }
}

}  // namespace legi::perception
