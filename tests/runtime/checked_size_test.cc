// The checked size arithmetic of checked_size.h: exact results that fit, and
// a refusal for every result that does not, signed or not.
#include "ariadne/checked_size.h"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

namespace ariadne {
namespace {

constexpr uint64_t kMax64 = std::numeric_limits<uint64_t>::max();

TEST(CheckedSizeTest, MulAndAddGiveTheExactResultWhenItFits) {
  uint64_t out = 0;
  EXPECT_TRUE(CheckedMul(uint64_t{1} << 31, uint64_t{1} << 32, &out));
  EXPECT_EQ(out, uint64_t{1} << 63);
  EXPECT_TRUE(CheckedAdd(kMax64 - 1, 1, &out));
  EXPECT_EQ(out, kMax64);
  size_t bytes = 0;
  EXPECT_TRUE(CheckedMul(640, 480, &bytes));
  EXPECT_EQ(bytes, size_t{640 * 480});
}

// The manifest's wrap: 2^62 + 2 floats of 4 bytes are 8 bytes modulo 2^64.
TEST(CheckedSizeTest, RefusesAProductThatWraps) {
  uint64_t out = 0;
  EXPECT_FALSE(CheckedMul((uint64_t{1} << 62) + 2, sizeof(float), &out));
  EXPECT_FALSE(CheckedMul(kMax64, 2, &out));
  EXPECT_FALSE(CheckedAdd(kMax64, 1, &out));
  int32_t narrow = 0;
  EXPECT_FALSE(CheckedMul(1 << 16, 1 << 15, &narrow));
  EXPECT_TRUE(CheckedMul(1 << 16, (1 << 15) - 1, &narrow));
}

// A negative result does not fit an unsigned type: a height of 0 makes
// (height - 1) * stride negative, which must not become a huge length.
TEST(CheckedSizeTest, RefusesANegativeResultInAnUnsignedType) {
  size_t out = 0;
  EXPECT_FALSE(CheckedMul(-1, 640, &out));
  EXPECT_FALSE(CheckedAdd(-5, 3, &out));
  EXPECT_TRUE(CheckedAdd(-5, 8, &out));
  EXPECT_EQ(out, 3u);
}

TEST(CheckedSizeTest, ProductsOfSeveralFactorsAndOfRanges) {
  uint64_t out = 0;
  EXPECT_TRUE(CheckedProduct(&out));
  EXPECT_EQ(out, 1u);
  EXPECT_TRUE(CheckedProduct(&out, 640, 480, 4));
  EXPECT_EQ(out, uint64_t{640 * 480 * 4});
  EXPECT_FALSE(CheckedProduct(&out, uint64_t{1} << 32, uint64_t{1} << 32));
  // 2^31 cubed times 8 is 2^96: 0 modulo 2^64, an empty tensor if unchecked.
  const std::vector<int64_t> shape = {int64_t{1} << 31, int64_t{1} << 31, int64_t{1} << 31, 8};
  EXPECT_FALSE(CheckedRangeProduct(shape, &out));
  EXPECT_TRUE(CheckedRangeProduct(std::vector<int64_t>{3, 0, 5}, &out));
  EXPECT_EQ(out, 0u);
  EXPECT_FALSE(CheckedRangeProduct(std::vector<int64_t>{3, -1}, &out));
}

// Usable in constant expressions, as the runtime's sizes are.
static_assert([] {
  size_t out = 0;
  return CheckedMul(size_t{8}, size_t{8}, &out) && out == 64;
}());

}  // namespace
}  // namespace ariadne
