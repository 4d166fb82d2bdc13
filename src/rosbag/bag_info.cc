// Summarise and SummaryText (legi/rosbag/bag.h): `legipulate bag-info`, read with rosbag's
// View. One of the two files that include ROS's headers.
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "legi/common/error.h"
#include "legi/rosbag/bag.h"

namespace legi::rosbag {

BagSummary Summarise(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "", "no such file");
  BagSummary s;
  s.path = path;
  s.size_bytes = std::filesystem::file_size(path);
  try {
    ::rosbag::Bag bag(path, ::rosbag::bagmode::Read);
    ::rosbag::View all(bag);
    std::map<std::string, BagSummary::Topic> topics;
    // a topic may have several connections (one per append): counted together
    for (const ::rosbag::ConnectionInfo* c : all.getConnections()) {
      BagSummary::Topic& t = topics[c->topic];
      t.name = c->topic;
      t.type = c->datatype;
      if (c->header && c->header->count("latching") && c->header->at("latching") == "1") {
        t.latched = true;
      }
    }
    for (auto& [name, t] : topics) {
      ::rosbag::View one(bag, ::rosbag::TopicQuery(name));
      t.messages = one.size();
      s.messages += t.messages;
      s.topics.push_back(t);
    }
    if (s.messages) {
      s.start_s = all.getBeginTime().toSec();
      s.end_s = all.getEndTime().toSec();
    }
  } catch (const ::rosbag::BagException& e) {
    throw InputError(path, "", std::string("not a readable ROS bag: ") + e.what());
  }
  return s;
}

std::string SummaryText(const BagSummary& s) {
  std::ostringstream o;
  char line[256];
  o << "path:      " << s.path << "\n";
  std::snprintf(line, sizeof(line), "duration:  %.3f s\n", s.end_s - s.start_s);
  o << line;
  std::snprintf(line, sizeof(line), "start:     %.3f (simulated %.3f s)\nend:       %.3f "
                "(simulated %.3f s)\n", s.start_s, s.start_s - kEpochS, s.end_s,
                s.end_s - kEpochS);
  o << line;
  std::snprintf(line, sizeof(line), "size:      %.1f MB\nmessages:  %llu\n",
                s.size_bytes / 1e6, static_cast<unsigned long long>(s.messages));
  o << line;
  o << "topics:\n";
  for (const BagSummary::Topic& t : s.topics) {
    std::snprintf(line, sizeof(line), "  %-36s %7llu msgs : %s%s\n", t.name.c_str(),
                  static_cast<unsigned long long>(t.messages), t.type.c_str(),
                  t.latched ? " (latched)" : "");
    o << line;
  }
  return o.str();
}

}  // namespace legi::rosbag
