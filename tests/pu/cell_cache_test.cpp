// The PU's box cache (pu/cell_cache.h) under a count and a byte budget (--cache-cells,
// --node-memory): least recently used boxes leave first, what it holds never exceeds the
// budget, and hits, misses and evictions are counted.
#include "pu/cell_cache.h"

#include <gtest/gtest.h>

namespace setmpi {
namespace {

BoxPtr BoxOf(size_t blocks) {
    auto box = std::make_shared<CachedBox>();
    box->blocks.resize(blocks);
    return box;
}

TEST(CellCache, ByteBudgetEvictsLeastRecentlyUsed) {
    const size_t one = BoxBytes(*BoxOf(10));
    CellCache cache(SIZE_MAX, 3 * one);  // room for three boxes of ten blocks
    for (uint32_t b = 0; b < 3; ++b) cache.Insert(0, b, BoxOf(10));
    EXPECT_EQ(cache.Size(), 3u);
    EXPECT_EQ(cache.Evictions(), 0u);
    EXPECT_NE(cache.Find(0, 0), nullptr);  // box 0 is now the most recent
    cache.Insert(0, 3, BoxOf(10));         // box 1, the least recent, goes
    EXPECT_EQ(cache.Evictions(), 1u);
    EXPECT_EQ(cache.Find(0, 1), nullptr);
    EXPECT_NE(cache.Find(0, 0), nullptr);
    EXPECT_NE(cache.Find(0, 2), nullptr);
    EXPECT_NE(cache.Find(0, 3), nullptr);
    EXPECT_LE(cache.Bytes(), 3 * one);
    EXPECT_EQ(cache.Hits(), 4u);
    EXPECT_EQ(cache.Misses(), 1u);
    // A box larger than the whole budget is not kept, and takes the others with it.
    cache.Insert(1, 0, BoxOf(100));
    EXPECT_EQ(cache.Size(), 0u);
    EXPECT_EQ(cache.Bytes(), 0u);
    EXPECT_EQ(cache.Evictions(), 5u);
    EXPECT_LE(cache.PeakBytes(), 3 * one + BoxBytes(*BoxOf(100)));
}

TEST(CellCache, CountBudgetAndReplacement) {
    CellCache cache(2);
    cache.Insert(0, 1, BoxOf(1));
    cache.Insert(0, 2, BoxOf(1));
    cache.Insert(0, 1, BoxOf(5));  // replaced, refreshed: box 2 is the oldest
    EXPECT_EQ(cache.Bytes(), BoxBytes(*BoxOf(1)) + BoxBytes(*BoxOf(5)));
    cache.Insert(0, 3, BoxOf(1));
    EXPECT_EQ(cache.Find(0, 2), nullptr);
    EXPECT_NE(cache.Find(0, 1), nullptr);
    EXPECT_EQ(cache.Evictions(), 1u);
    CellCache none(0);
    none.Insert(0, 1, BoxOf(1));
    EXPECT_EQ(none.Size(), 0u);
}

}  // namespace
}  // namespace setmpi
