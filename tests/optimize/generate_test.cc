// `legipulate generate`'s benchmark: the same seed writes the same bytes, every file is a scenario
// the reader takes, the split and bad options.
#include <gtest/gtest.h>

#include <filesystem>
#include <cmath>
#include <set>

#include "cli_util.h"
#include "legi/common/error.h"
#include "legi/optimize/generate.h"
#include "legi/scenario/scenario.h"

namespace {
namespace fs = std::filesystem;
using legi::optimize::GenerateOptions;
using legi::optimize::WriteBenchmark;

std::string TempDir(const std::string& name) { return legi::test::TempDir("legi_generate", name); }

TEST(Generate, SameSeedSameBytesAndEveryFileIsAScenario) {
  const std::string a = TempDir("a"), b = TempDir("b"), c = TempDir("c");
  GenerateOptions o;
  o.count = 40;
  o.seed = 7;
  o.out = a;
  const auto files_a = WriteBenchmark(o);
  o.out = b;
  const auto files_b = WriteBenchmark(o);
  ASSERT_EQ(files_a.size(), 40u);
  std::set<std::string> shapes, surfaces;
  int fixed = 0;
  for (size_t i = 0; i < files_a.size(); ++i) {
    EXPECT_EQ(fs::path(files_a[i]).filename(), fs::path(files_b[i]).filename());
    EXPECT_EQ(legi::test::ReadText(files_a[i]), legi::test::ReadText(files_b[i])) << files_a[i];
    legi::scenario::Scenario s = legi::scenario::LoadScenario(files_a[i]);
    ASSERT_EQ(s.objects.size(), 1u) << files_a[i];
    EXPECT_TRUE(s.walk.enabled) << files_a[i];
    EXPECT_EQ(s.walk.distance_m, 1.0);
    EXPECT_TRUE(s.expect.Met(legi::scenario::Outcome::kCleared));
    EXPECT_TRUE(s.expect.Met(legi::scenario::Outcome::kOverloadAbort));
    EXPECT_FALSE(s.expect.Met(legi::scenario::Outcome::kShutdown));
    EXPECT_FALSE(s.expect.Met(legi::scenario::Outcome::kFell));
    const auto& ob = s.objects[0];
    EXPECT_GE(ob.x_m, 0.30);
    EXPECT_LE(ob.x_m, 0.45);
    EXPECT_LE(std::abs(ob.y_m), 0.10);
    shapes.insert(std::string(ob.shape == legi::scenario::Shape::kBox ? "box" : "cylinder") +
                  (ob.lying ? " lying" : ""));
    surfaces.insert(s.surface);
    fixed += ob.fixed;
  }
  // 40 draws cover the distribution's kinds
  EXPECT_EQ(shapes.size(), 3u);
  EXPECT_EQ(surfaces.size(), 3u);
  EXPECT_GT(fixed, 0);
  // another seed, other files
  o.out = c;
  o.seed = 8;
  const auto files_c = WriteBenchmark(o);
  EXPECT_NE(legi::test::ReadText(files_c[0]), legi::test::ReadText(files_a[0]));
}

TEST(Generate, SplitWritesTrainAndTest) {
  const std::string d = TempDir("split");
  GenerateOptions o;
  o.count = 10;
  o.seed = 3;
  o.out = d;
  o.split = "train=0.7";
  WriteBenchmark(o);
  EXPECT_EQ(legi::scenario::ScenarioFiles(d + "/train").size(), 7u);
  EXPECT_EQ(legi::scenario::ScenarioFiles(d + "/test").size(), 3u);
  // a folder that holds scenarios already is refused, nothing rewritten
  EXPECT_THROW(WriteBenchmark(o), legi::InputError);
}

TEST(Generate, BadOptionsExitTwoAndWriteNothing) {
  const std::string d = TempDir("bad");
  for (const std::string args : {"--count 0", "--count 5 --split train=1.5",
                                 "--count 5 --split test=0.5", "--count 1 --split train=0.5",
                                 "--count 5 --seed -1"}) {
    legi::test::Result r = legi::test::Legipulate("generate " + args + " --out " + d);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(d)) << args;
  }
  legi::test::Result r = legi::test::Legipulate("generate --count 3 --seed 5 --out " + d);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(legi::scenario::ScenarioFiles(d).size(), 3u);
}

}  // namespace
