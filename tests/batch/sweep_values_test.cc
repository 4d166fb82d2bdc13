// A sweep's --vary values, its dotted keys into a scenario and the variants they make.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "legi/batch/sweep.h"
#include "legi/common/error.h"
#include "test_util.h"

namespace {
using legi::InputError;
using legi::batch::MakeVariants;
using legi::batch::ParseSweepValues;
using legi::batch::ParseVary;
using legi::batch::SetScenarioKey;
using legi::batch::SweepAxis;
using legi::batch::SweepValue;

std::vector<std::string> Texts(const std::vector<SweepValue>& values) {
  std::vector<std::string> out;
  for (const auto& v : values) out.push_back(v.text);
  return out;
}

// the message of the InputError that f throws ("" when it throws none)
template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::string kBase = legi::test::Source("scenarios/paper/object2_carpet.yaml");

TEST(SweepValues, ListsOfNumbersAndWords) {
  auto v = ParseSweepValues("0.39, 0.8,1e-1", "objects.0.mass_kg");
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(Texts(v), (std::vector<std::string>{"0.39", "0.8", "1e-1"}));
  for (const auto& x : v) EXPECT_TRUE(x.numeric);
  EXPECT_DOUBLE_EQ(v[0].number, 0.39);
  EXPECT_DOUBLE_EQ(v[2].number, 0.1);

  auto w = ParseSweepValues("carpet,marble,concrete", "surface");
  EXPECT_EQ(Texts(w), (std::vector<std::string>{"carpet", "marble", "concrete"}));
  for (const auto& x : w) EXPECT_FALSE(x.numeric);

  SweepAxis mixed{"k", ParseSweepValues("1,abc", "k")};
  EXPECT_TRUE(mixed.values[0].numeric);
  EXPECT_FALSE(mixed.values[1].numeric);
  EXPECT_FALSE(mixed.Numeric());
  EXPECT_TRUE((SweepAxis{"k", v}).Numeric());
  EXPECT_EQ(ParseSweepValues("7", "k").size(), 1u);
}

TEST(SweepValues, RangesIncludeStopOnTheGridDespiteRounding) {
  // 0.8 / 0.2 is 3.9999999999999996 in binary: still five values, the last one exactly 1.0
  auto v = ParseSweepValues("0.2:1.0:0.2", "m");
  EXPECT_EQ(Texts(v), (std::vector<std::string>{"0.2", "0.4", "0.6", "0.8", "1"}));
  for (size_t i = 0; i < v.size(); ++i) {
    EXPECT_TRUE(v[i].numeric);
    EXPECT_NEAR(v[i].number, 0.2 * (i + 1), 1e-12);
  }
  EXPECT_EQ(v.back().number, 1.0);
  EXPECT_EQ(Texts(ParseSweepValues("0.1:0.3:0.1", "m")),
            (std::vector<std::string>{"0.1", "0.2", "0.3"}));
  // stop off the grid: left out
  EXPECT_EQ(Texts(ParseSweepValues("0:1:0.3", "m")),
            (std::vector<std::string>{"0", "0.3", "0.6", "0.9"}));
  // integers stay integers (an integer key such as seed or attempts reads them)
  EXPECT_EQ(Texts(ParseSweepValues("1:5:2", "seed")), (std::vector<std::string>{"1", "3", "5"}));
  EXPECT_EQ(Texts(ParseSweepValues("-10:10:10", "y")),
            (std::vector<std::string>{"-10", "0", "10"}));
  EXPECT_EQ(ParseSweepValues("2:2:1", "k").size(), 1u);
}

TEST(SweepValues, BadValuesAreErrorsNamingTheKey) {
  for (const char* bad : {"", " ", "0.1:0.5", "0.1:0.5:0", "0.1:0.5:-0.1", "a:b:c",
                                 "0.5:0.1:0.1", "1,,2", "1,", "1,1.0", "carpet,carpet",
                                 "0:1:0.1,2", "1:2:3:4", "0:1000000:1"}) {
    std::string e = ErrorOf([&] { ParseSweepValues(bad, "objects.0.mass_kg"); });
    EXPECT_NE(e.find("objects.0.mass_kg"), std::string::npos) << "'" << bad << "': " << e;
    EXPECT_NE(e.find("--vary"), std::string::npos) << e;
  }
  EXPECT_NE(ErrorOf([] { ParseSweepValues("0.1:0.5:0", "m"); }).find("step"), std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseSweepValues("1,1.0", "m"); }).find("twice"), std::string::npos);
}

TEST(SweepValues, VaryArguments) {
  SweepAxis a = ParseVary("objects.00.mass_kg=0.39,0.8");
  EXPECT_EQ(a.key, "objects.0.mass_kg");  // an index is a number: 00 is 0
  EXPECT_EQ(a.values.size(), 2u);
  EXPECT_NE(ErrorOf([] { ParseVary("objects.0.mass_kg"); }).find("KEY=VALUES"), std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseVary("=1"); }).find("KEY=VALUES"), std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseVary("objects..mass_kg=1"); }).find("objects..mass_kg"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseVary("name=a,b"); }).find("name"), std::string::npos);
}

TEST(SweepKeys, SetsANestedValue) {
  std::string text = ReadFile(kBase);
  auto s = legi::scenario::ParseScenario(SetScenarioKey(text, kBase, "objects.0.mass_kg", "0.8"),
                                         "t");
  EXPECT_DOUBLE_EQ(s.objects[0].mass_kg, 0.8);
  EXPECT_DOUBLE_EQ(s.objects[0].y_m, -0.030);  // the rest as it was
  s = legi::scenario::ParseScenario(SetScenarioKey(text, kBase, "objects.0.position_mm.1", "45"),
                                    "t");
  EXPECT_DOUBLE_EQ(s.objects[0].y_m, 0.045);
  EXPECT_DOUBLE_EQ(s.objects[0].x_m, 0.360);
  EXPECT_DOUBLE_EQ(s.objects[0].mass_kg, 0.39);
  s = legi::scenario::ParseScenario(SetScenarioKey(text, kBase, "surface", "marble"), "t");
  EXPECT_EQ(s.surface, "marble");
  s = legi::scenario::ParseScenario(SetScenarioKey(text, kBase, "robot.yaw_deg", "90"), "t");
  EXPECT_NEAR(s.robot_yaw_rad, M_PI / 2, 1e-12);
}

TEST(SweepKeys, UnknownKeysAndIndicesOutOfRangeNameTheKey) {
  std::string text = ReadFile(kBase);
  struct Case {
    std::string key, says;
  };
  for (const Case& c : {Case{"objects.0.mass", "not in the scenario"},
                        Case{"attempts", "not in the scenario"},
                        Case{"objects.1.mass_kg", "out of range"},
                        Case{"objects.0.position_mm.2", "out of range"},
                        Case{"objects.first.mass_kg", "expected an index"},
                        Case{"objects.0.size_mm", "list"}, Case{"objects", "list"},
                        Case{"robot", "mapping"}, Case{"surface.kind", "single value"}}) {
    std::string e = ErrorOf([&] { SetScenarioKey(text, kBase, c.key, "1"); });
    EXPECT_NE(e.find(kBase + ": " + c.key + ":"), std::string::npos) << c.key << ": " << e;
    EXPECT_NE(e.find(c.says), std::string::npos) << c.key << ": " << e;
  }
}

TEST(SweepVariants, CartesianProductOfValidScenarios) {
  std::vector<SweepAxis> axes = {ParseVary("surface=carpet,marble"),
                                 ParseVary("objects.0.mass_kg=0.39:0.79:0.2")};
  auto variants = MakeVariants(kBase, axes, "/tmp/nowhere/variants");
  ASSERT_EQ(variants.size(), 6u);
  std::set<std::string> names, files;
  for (size_t i = 0; i < variants.size(); ++i) {
    const auto& v = variants[i];
    // the first axis varies slowest
    EXPECT_EQ(v.values[0].text, i < 3 ? "carpet" : "marble");
    EXPECT_NEAR(v.values[1].number, 0.39 + 0.2 * (i % 3), 1e-12);
    names.insert(v.name);
    files.insert(v.file);
    EXPECT_EQ(v.file, "/tmp/nowhere/variants/" + v.name + ".yaml");
    EXPECT_EQ(v.name.rfind("object2_carpet__", 0), 0u) << v.name;
    // the text is a scenario of its own, with the values in it, as the parser reads it
    auto s = legi::scenario::ParseScenario(v.text, v.file);
    EXPECT_EQ(s.name, v.name);
    EXPECT_EQ(s.surface, v.values[0].text);
    EXPECT_DOUBLE_EQ(s.objects[0].mass_kg, v.values[1].number);
    EXPECT_EQ(s.expect.outcome, legi::scenario::Outcome::kCleared);
    EXPECT_EQ(v.scenario.name, v.name);
  }
  EXPECT_EQ(variants[0].name, "object2_carpet__surface=carpet__mass_kg=0.39");
  EXPECT_EQ(variants[5].name, "object2_carpet__surface=marble__mass_kg=0.79");
  EXPECT_EQ(names.size(), 6u);
  EXPECT_EQ(files.size(), 6u);

  // keys with the same last word are told apart by what comes before
  auto two = MakeVariants(kBase, {ParseVary("objects.0.position_mm.0=350"),
                                  ParseVary("objects.0.position_mm.1=-20")}, "v");
  EXPECT_EQ(two[0].name, "object2_carpet__position_mm.0=350__position_mm.1=-20");
}

TEST(SweepVariants, AValueTheParserRejectsNamesTheFileTheValueAndTheKey) {
  std::string e = ErrorOf([] {
    MakeVariants(kBase, {ParseVary("objects.0.mass_kg=0.39,-1")}, "v");
  });
  EXPECT_NE(e.find(kBase), std::string::npos) << e;
  EXPECT_NE(e.find("objects.0.mass_kg=-1"), std::string::npos) << e;
  EXPECT_NE(e.find("objects[0].mass_kg"), std::string::npos) << e;
  e = ErrorOf([] { MakeVariants(kBase, {ParseVary("objects.0.shape=pyramid")}, "v"); });
  EXPECT_NE(e.find("objects[0].shape"), std::string::npos) << e;
  e = ErrorOf([] { MakeVariants(kBase, {ParseVary("seed=1.5")}, "v"); });
  EXPECT_NE(e.find("seed"), std::string::npos) << e;
  e = ErrorOf([] {
    MakeVariants(kBase, {ParseVary("surface=carpet"), ParseVary("surface=marble")}, "v");
  });
  EXPECT_NE(e.find("given twice"), std::string::npos) << e;
}

}  // namespace
