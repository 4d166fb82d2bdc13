// The Wilson score interval that every success rate and regression check is reported with.
#include <gtest/gtest.h>

#include <cmath>

#include "legi/batch/batch.h"

namespace legi::batch {
namespace {

TEST(Wilson95, KnownValues) {
  // 20 of 20: the lower bound 20 / (20 + z^2) = 0.8389
  auto [lo, hi] = Wilson95(20, 20);
  EXPECT_NEAR(lo, 20.0 / (20.0 + 1.959963984540054 * 1.959963984540054), 1e-12);
  EXPECT_DOUBLE_EQ(hi, 1.0);
  // 0 of 20: mirrored
  auto [lo0, hi0] = Wilson95(0, 20);
  EXPECT_DOUBLE_EQ(lo0, 0.0);
  EXPECT_NEAR(hi0, 1.0 - lo, 1e-12);
  // 5 of 10: symmetric about 0.5, 0.2366 to 0.7634 (the textbook value)
  auto [l5, h5] = Wilson95(5, 10);
  EXPECT_NEAR(l5, 0.2366, 1e-4);
  EXPECT_NEAR(h5, 0.7634, 1e-4);
  EXPECT_NEAR(l5 + h5, 1.0, 1e-12);
}

TEST(Wilson95, NarrowsWithTrialsAndNoTrialsIsEverything) {
  auto [a_lo, a_hi] = Wilson95(9, 10);
  auto [b_lo, b_hi] = Wilson95(90, 100);
  EXPECT_LT(b_hi - b_lo, a_hi - a_lo);
  EXPECT_LT(a_lo, 0.9);
  EXPECT_GT(a_hi, 0.9);
  auto [n_lo, n_hi] = Wilson95(0, 0);
  EXPECT_DOUBLE_EQ(n_lo, 0.0);
  EXPECT_DOUBLE_EQ(n_hi, 1.0);
}

}  // namespace
}  // namespace legi::batch
