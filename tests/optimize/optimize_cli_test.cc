// `legipulate optimize` as a user runs it: bad keys and ranges refused before anything runs, and a
// tiny real optimisation (2 generations of 4, 1 trial each, on 2 generated scenarios) run, resumed
// and run again with another --jobs.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "test_util.h"

namespace {
namespace fs = std::filesystem;
using legi::test::Legipulate;
using legi::test::ReadText;
using legi::test::Result;
using nlohmann::json;

std::string TempDir(const std::string& name) { return legi::test::TempDir("legi_optimize", name); }

// two generated scenarios (benchmark seed 11) in a folder of their own
std::string Training() {
  static const std::string d = [] {
    const std::string t = TempDir("training");
    Result r = Legipulate("generate --count 2 --seed 11 --out " + t);
    EXPECT_EQ(r.code, 0) << r.output;
    return t;
  }();
  return d;
}

TEST(OptimizeCli, BadKeysAndRangesExitTwoBeforeAnythingRuns) {
  const std::string out = TempDir("bad");
  struct Case {
    std::string args, names;
  };
  for (const Case& c : {
           Case{"push_aside --vary points.final.nope[0]=0:1", "points.final.nope"},
           Case{"push_aside --vary points.final.offset=0:1", "points.final.offset"},  // a list
           Case{"push_aside --vary points.final.offset[3]=0:1", "points.final.offset[3]"},
           Case{"push_aside --vary tip_speed_m_s=0.2:0.1", "tip_speed_m_s"},    // LO above HI
           Case{"push_aside --vary tip_speed_m_s=0.1", "tip_speed_m_s"},        // no range
           Case{"push_aside --vary tip_speed_m_s=-0.1:0.2", "tip_speed_m_s"},   // the reader's rule
           Case{"push_aside --vary key_point=0:9", "key_point"},                // 1..5
           Case{"push_aside --vary description=0:1", "description"},            // not a number
           Case{"push_aside --vary tip_speed_m_s=0.1:0.2 --vary tip_speed_m_s=0.1:0.3",
                "given twice"},
           Case{"pull_back --vary tip_speed_m_s=0.1:0.2", "pull_back"},        // no such behaviour
           Case{"push_aside --vary tip_speed_m_s=0.1:0.2 --population 4", "--population"},
           Case{"push_aside --vary tip_speed_m_s=0.1:0.2 --algorithm de", "--algorithm"}}) {
    Result r = Legipulate("optimize " + c.args + " --scenarios " + Training() +
                          " --generations 1 --population 5 --out " + out);
    // CLI11 takes the last --population given
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.names), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

// history.json with the candidates' values and scores, generation by generation
json History(const std::string& dir) { return json::parse(ReadText(dir + "/history.json")); }

TEST(OptimizeCli, TinyOptimisationRunsResumesAndIsTheSameWithOneOrTwoJobs) {
  const std::string a = TempDir("two_jobs"), b = TempDir("one_job");
  const std::string args = "optimize push_aside --scenarios " + Training() +
                           " --vary 'points.final.offset[1]=-0.5:-0.3' --vary "
                           "tip_speed_m_s=0.10:0.18 --generations 2 --population 4 --algorithm "
                           "xnes --trials 1 --seed 3";
  Result r = Legipulate(args + " --jobs 2 --out " + a);
  ASSERT_EQ(r.code, 0) << r.output;
  json h = History(a);
  ASSERT_EQ(h["generations"].size(), 3u);  // generation 0 (the behaviour as it is), then 2
  EXPECT_EQ(h["generations"][0]["candidates"].size(), 1u);
  for (int g = 1; g <= 2; ++g) {
    const json& cands = h["generations"][g]["candidates"];
    ASSERT_EQ(cands.size(), 4u);
    for (const json& c : cands) {
      EXPECT_EQ(c["trials"], 2);  // 2 scenarios, 1 trial each
      const double off = c["values"]["points.final.offset[1]"].get<double>();
      const double speed = c["values"]["tip_speed_m_s"].get<double>();
      EXPECT_GE(off, -0.5);
      EXPECT_LE(off, -0.3);
      EXPECT_GE(speed, 0.10);
      EXPECT_LE(speed, 0.18);
      EXPECT_LE(c["fitness"].get<double>(), 1.0);
    }
  }
  // the candidates differ: the search moved
  EXPECT_NE(h["generations"][1]["candidates"][0]["values"],
            h["generations"][1]["candidates"][1]["values"]);
  EXPECT_TRUE(fs::exists(a + "/best.yaml"));
  EXPECT_TRUE(fs::exists(a + "/best_model.yaml"));
  // the learning curve (where python3 has matplotlib)
  if (legi::test::Shell("/usr/bin/python3 -c 'import matplotlib'").code == 0) {
    Result plot = legi::test::Shell("/usr/bin/python3 " + legi::test::Source("tools/plot_optimize.py") +
                                    " " + a);
    EXPECT_EQ(plot.code, 0) << plot.output;
    EXPECT_GT(fs::file_size(a + "/learning_curve.png"), 1000u);
  }
  // run takes the best behaviours file
  std::string scen;
  for (const auto& e : fs::directory_iterator(Training())) {
    if (scen.empty() || e.path().string() < scen) scen = e.path().string();
  }
  Result run = Legipulate("run " + scen + " --behaviours " + a + "/best.yaml --out " + a + "/run");
  EXPECT_TRUE(run.code == 0 || run.code == 1) << run.output;
  EXPECT_TRUE(fs::exists(a + "/run/result.json")) << run.output;
  // resumed: no trial runs again, the same history
  const std::string before = ReadText(a + "/history.json");
  Result again = Legipulate(args + " --jobs 2 --resume --out " + a);
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_EQ(ReadText(a + "/history.json"), before);
  for (int g = 0; g <= 2; ++g) {
    char dir[32];
    std::snprintf(dir, sizeof dir, "/gen_%03d/batch/results.json", g);
    EXPECT_EQ(json::parse(ReadText(a + dir))["trials_run"], 0) << dir;
  }
  // without --resume the folder is refused
  EXPECT_EQ(Legipulate(args + " --out " + a).code, 2);
  // one job: the same history, byte for byte
  Result one = Legipulate(args + " --jobs 1 --out " + b);
  ASSERT_EQ(one.code, 0) << one.output;
  EXPECT_EQ(ReadText(b + "/history.json"), before);
}

}  // namespace
