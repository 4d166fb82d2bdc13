// The tests' reader of a bag's message counts, with rosbag's own C++ API.
#pragma once

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <map>
#include <string>

namespace legi::test {

// messages per topic in the bag at `path`
inline std::map<std::string, int> BagCounts(const std::string& path) {
  ::rosbag::Bag bag(path, ::rosbag::bagmode::Read);
  ::rosbag::View view(bag);
  std::map<std::string, int> n;
  for (const ::rosbag::MessageInstance& m : view) ++n[m.getTopic()];
  return n;
}

}  // namespace legi::test
