// The row cache (solve/progressive.h): least recently used rows go first when the byte budget
// would be passed, a lookup counts as a use, a row larger than the whole budget is not kept,
// and the counts it reports (bytes, peak, evictions) are what happened.
#include <gtest/gtest.h>

#include "solve/progressive.h"

namespace rad {
namespace {

// A row of n entries: n * 8 bytes of capacity exactly.
SparseRow rowOf(size_t n, uint32_t tag) {
  SparseRow r;
  r.element.reserve(n), r.factor.reserve(n);
  for (size_t k = 0; k < n; ++k) r.element.push_back(uint32_t(k)), r.factor.push_back(float(tag));
  return r;
}

TEST(RowCache, EvictsTheLeastRecentlyUsedToStayUnderItsBudget) {
  const size_t rowBytes = rowOf(100, 0).bytes();  // 800
  RowCache cache(3 * rowBytes);                     // room for three rows
  cache.insert(1, rowOf(100, 1));
  cache.insert(2, rowOf(100, 2));
  cache.insert(3, rowOf(100, 3));
  EXPECT_EQ(cache.size(), 3u);
  EXPECT_EQ(cache.bytes(), 3 * rowBytes);
  ASSERT_NE(cache.find(1), nullptr);  // 1 is now the most recent; 2 the least
  cache.insert(4, rowOf(100, 4));
  EXPECT_FALSE(cache.contains(2)) << "the least recently used row goes first";
  EXPECT_TRUE(cache.contains(1) && cache.contains(3) && cache.contains(4));
  EXPECT_EQ(cache.evictions(), 1u);
  EXPECT_EQ(cache.find(4)->factor[0], 4.0f);
  // A row needing two slots evicts the two least recent (3, then 1).
  cache.insert(5, rowOf(200, 5));
  EXPECT_FALSE(cache.contains(3));
  EXPECT_FALSE(cache.contains(1));
  EXPECT_TRUE(cache.contains(4) && cache.contains(5));
  EXPECT_EQ(cache.evictions(), 3u);
  EXPECT_LE(cache.bytes(), 3 * rowBytes);
  EXPECT_EQ(cache.peakBytes(), 3 * rowBytes);
}

TEST(RowCache, ARowLargerThanTheBudgetIsNotKeptAndEvictsNothing) {
  RowCache cache(rowOf(100, 0).bytes());
  cache.insert(1, rowOf(100, 1));
  cache.insert(2, rowOf(101, 2));  // one entry too many
  EXPECT_FALSE(cache.contains(2));
  EXPECT_TRUE(cache.contains(1));
  EXPECT_EQ(cache.evictions(), 0u);
}

TEST(RowCache, ReplacingARowKeepsTheByteCountRight) {
  RowCache cache(10 * rowOf(100, 0).bytes());
  cache.insert(7, rowOf(100, 1));
  cache.insert(7, rowOf(50, 2));
  EXPECT_EQ(cache.size(), 1u);
  EXPECT_EQ(cache.bytes(), rowOf(50, 0).bytes());
  EXPECT_EQ(cache.find(7)->factor[0], 2.0f);
}

}  // namespace
}  // namespace rad
