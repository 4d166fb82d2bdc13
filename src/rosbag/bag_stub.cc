// BagWriter and Summarise (legi/rosbag/bag.h) in a build without Debian's rosbag packages:
// asking for a bag is bad input that says what to install.
#include "legi/common/error.h"
#include "legi/rosbag/bag.h"

namespace legi::rosbag {
namespace {

[[noreturn]] void NoRosbag(const std::string& path) {
  throw InputError(path, "", "this legipulate was built without ROS bags: install librosbag-dev, "
                             "libsensor-msgs-dev, libvisualization-msgs-dev, libtf2-msgs-dev "
                             "(tools/setup.sh does) and build it again");
}

}  // namespace

struct BagWriter::Impl {};

BagWriter::BagWriter(const std::string& path, double) : path_(path) { NoRosbag(path); }
BagWriter::~BagWriter() = default;
void BagWriter::Due(double) {}
void BagWriter::RobotDescription(double, const std::string&) {}
void BagWriter::StaticTransforms(double, const std::vector<Transform>&) {}
void BagWriter::Transforms(double, const std::vector<Transform>&) {}
void BagWriter::Joints(const std::string&, double, const JointStates&) {}
void BagWriter::Depth(const DepthImage&, const perception::Cloud&) {}
void BagWriter::Markers(double, const std::vector<Marker>&) {}
void BagWriter::Event(double, const std::string&) {}
void BagWriter::Flush() {}
void BagWriter::Close() {}

BagSummary Summarise(const std::string& path) { NoRosbag(path); }
std::string SummaryText(const BagSummary&) { return ""; }

}  // namespace legi::rosbag
