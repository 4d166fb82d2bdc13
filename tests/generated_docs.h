// The docs' generated sections: what a file holds between <!-- fields: NAME --> and
// <!-- end fields --> must be what the declarations make. With LEGI_REGENERATE_DOCS=1 the file
// is rewritten in place instead (then review the diff).
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace legi::test {

inline void ExpectGeneratedSections(
    const std::string& path, const std::vector<std::pair<std::string, std::string>>& sections,
    const std::string& test_binary) {
  std::string text;
  {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  const char* regenerate = std::getenv("LEGI_REGENERATE_DOCS");
  std::string out = text;
  for (const auto& [name, table] : sections) {
    const std::string open = "<!-- fields: " + name + " -->\n", close = "<!-- end fields -->";
    const size_t at = out.find(open);
    ASSERT_NE(at, std::string::npos) << path << " has no " << open;
    const size_t from = at + open.size(), to = out.find(close, from);
    ASSERT_NE(to, std::string::npos) << path << ": " << open << " is not closed";
    if (regenerate && *regenerate) {
      out.replace(from, to - from, table);
    } else {
      EXPECT_EQ(out.substr(from, to - from), table)
          << path << ", " << name << ": run LEGI_REGENERATE_DOCS=1 " << test_binary;
    }
  }
  if (regenerate && *regenerate && out != text) std::ofstream(path) << out;
}

}  // namespace legi::test
