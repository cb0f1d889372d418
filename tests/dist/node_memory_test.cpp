// --node-memory's refusal (dist/node_memory.h): an AU whose share exceeds the node's memory
// stops the run, and the message names the AU, the sizes and how many AUs would do.
#include "dist/node_memory.h"

#include <gtest/gtest.h>

namespace setmpi {
namespace {

TEST(NodeMemory, RefusesAnAuShareThatDoesNotFitAndSaysHowManyAus) {
    DistributedOptions d;
    d.aus = 2;
    const RankLayout layout = RankLayout::Make(8, d);
    ASSERT_EQ(layout.aus.size(), 2u);
    std::vector<uint64_t> bytes(8, 0);
    bytes[size_t(layout.aus[0])] = 3 << 20;
    bytes[size_t(layout.aus[1])] = 5 << 20;
    d.nodeMemoryBytes = 4 << 20;
    d.nodeMemoryName = "ipsc2";
    const std::string why = AuShareRefusal(layout, d, bytes);
    EXPECT_NE(why.find("ipsc2 (4.0 MB)"), std::string::npos) << why;
    EXPECT_NE(why.find("rank " + std::to_string(layout.aus[1])), std::string::npos) << why;
    EXPECT_NE(why.find("5.0 MB"), std::string::npos) << why;
    EXPECT_NE(why.find("at least 3 AUs"), std::string::npos) << why;  // 5 MB x 2 AUs / 4 MB
    d.nodeMemoryBytes = 5 << 20;
    EXPECT_EQ(AuShareRefusal(layout, d, bytes), "");
    // Merged roles: the AU part of a rank gets half the node.
    d.roles = Roles::kMerged;
    d.aus = 0;
    const RankLayout merged = RankLayout::Make(2, d);
    std::vector<uint64_t> two{3 << 20, 3 << 20};
    EXPECT_NE(AuShareRefusal(merged, d, two), "");
    EXPECT_EQ(NodeCacheBudget(d), uint64_t(5 << 20) / 2);
}

}  // namespace
}  // namespace setmpi
