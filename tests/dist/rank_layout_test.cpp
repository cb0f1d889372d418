// The rank layout's descriptions: a watchdog that waits on a rank names the ranks the
// messages pass through too, since any of them may be the one that stopped.
#include "dist/rank_layout.h"

#include <gtest/gtest.h>

#include "dist/hypercube.h"

namespace setmpi {
namespace {

TEST(Hypercube, EcubeViaListsTheRanksBetween) {
    EXPECT_EQ(EcubeVia(1, 7), (std::vector<int>{3}));
    EXPECT_EQ(EcubeVia(7, 0), (std::vector<int>{6, 4}));
    EXPECT_EQ(EcubeVia(2, 3), std::vector<int>{});
    EXPECT_EQ(EcubeVia(5, 5), std::vector<int>{});
}

TEST(RankLayout, DescribeSendersNamesTheRoute) {
    const RankLayout layout = RankLayout::Make(8, DistributedOptions{});
    ASSERT_EQ(layout.RoleName(1), "AU");
    ASSERT_EQ(layout.RoleName(3), "PU");
    // --fault hang:3 at np 8: rank 7 waits on AU 1, whose answers pass through rank 3.
    EXPECT_EQ(layout.DescribeSenders({1}, 7, Topology::kHypercube), "1 (AU) via 3 (PU)");
    EXPECT_EQ(layout.DescribeSenders({1}, 3, Topology::kHypercube), "1 (AU)");
    EXPECT_EQ(layout.DescribeSenders({7, 2}, 0, Topology::kHypercube),
              "7 (PU) via 6 (PU) then 4 (PU), 2 (PU)");
    // Sent directly: no ranks between.
    EXPECT_EQ(layout.DescribeSenders({1}, 7, Topology::kFull), "1 (AU)");
}

}  // namespace
}  // namespace setmpi
