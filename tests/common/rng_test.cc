// The project's random numbers: the same sequence on every compiler and standard library (the
// values below were drawn with GCC 12 and Clang 14 on Debian 12 and agree), and the seeds of a
// trial's streams.
#include <gtest/gtest.h>

#include <array>
#include <random>
#include <set>

#include "legi/common/rng.h"

namespace legi {
namespace {

TEST(Rng, TheSequencesAreFixedValues) {
  Rng r(1);
  const std::array<uint64_t, 6> ints = {133877, 136407, 451216, 21024, 350899, 911360};
  for (uint64_t v : ints) EXPECT_EQ(r.UniformInt(1000003), v);
  Rng u(42);
  EXPECT_DOUBLE_EQ(u.Uniform(), 0.75515553295453897);
  EXPECT_DOUBLE_EQ(u.Uniform(), 0.63903139385469743);
  EXPECT_DOUBLE_EQ(u.Uniform(), 0.7521452007480266);
}

#if defined(__GLIBCXX__)
// RANSAC drew its samples with std::uniform_int_distribution before: with libstdc++ our integers
// are the same draws, so the ground planes found did not change when it moved to Rng
TEST(Rng, UniformIntIsLibstdcxxsDistributionOnTheSameEngine) {
  for (uint64_t n : {1ull, 2ull, 3ull, 1000ull, 38211ull, (1ull << 40) + 7}) {
    Rng ours(9);
    std::mt19937_64 engine(9);
    std::uniform_int_distribution<uint64_t> pick(0, n - 1);
    for (int i = 0; i < 1000; ++i) ASSERT_EQ(ours.UniformInt(n), pick(engine)) << "n " << n;
  }
}
#endif

TEST(Rng, UniformIntCoversItsRangeEvenly) {
  Rng r(3);
  std::array<int, 7> counts{};
  const int draws = 70000;
  for (int i = 0; i < draws; ++i) {
    uint64_t v = r.UniformInt(7);
    ASSERT_LT(v, 7u);
    ++counts[v];
  }
  // 10000 expected each; the standard deviation is about 93
  for (int c : counts) EXPECT_NEAR(c, draws / 7, 500);
  EXPECT_EQ(Rng(5).UniformInt(1), 0u);
}

TEST(TrialSeeds, EachStreamHasItsOwnSeedAndTheyFollowTheTrialSeed) {
  const TrialSeeds a{7}, b{7}, c{8};
  EXPECT_EQ(a.world(), b.world());
  EXPECT_EQ(a.camera(), b.camera());
  EXPECT_EQ(a.servos(), b.servos());
  EXPECT_EQ(std::set<uint64_t>({a.world(), a.camera(), a.servos()}).size(), 3u);
  EXPECT_NE(a.world(), c.world());
  EXPECT_NE(a.camera(), c.camera());
  EXPECT_NE(a.servos(), c.servos());
  // fixed values: a record's seed names the same world, noise and faults on every build
  EXPECT_EQ(a.world(), 309689372594955804ull);
  EXPECT_EQ(a.camera(), 16616101746815609346ull);
  EXPECT_EQ(a.servos(), 17001628187491596323ull);
}

}  // namespace
}  // namespace legi
