// The router's protocol checks (src/dist/router.cpp): a message to a rank that does not exist,
// or one whose header disagrees with its size, stops the run with both values named.
#include "dist/router.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "support/check_failure.h"
#include "support/inproc_transport.h"

namespace setmpi {
namespace {

using testutil::CheckFailureOf;

TEST(Router, DeliversAcrossTheHypercube) {
    testutil::InProcNetwork net(4);
    std::vector<std::unique_ptr<testutil::InProcTransport>> t;
    std::vector<std::unique_ptr<Router>> r;
    for (int k = 0; k < 4; ++k) {
        t.push_back(std::make_unique<testutil::InProcTransport>(net, k));
        r.push_back(std::make_unique<Router>(*t.back(), Topology::kHypercube));
    }
    const uint32_t item = 42;
    r[0]->Send(3, kMsgStop, 7, 1, &item, sizeof item);
    std::vector<char> m;
    EXPECT_FALSE(r[3]->Receive(m));  // not there yet: 0 -> 1 -> 3
    EXPECT_FALSE(r[1]->Receive(m));  // forwarded
    ASSERT_TRUE(r[3]->Receive(m));
    EXPECT_EQ(HeaderOf(m).hops, 2u);
    EXPECT_EQ(HeaderOf(m).aux, 7u);
    EXPECT_EQ(*ItemsOf<uint32_t>(m), 42u);
}

TEST(Router, ChecksDestinationAndMessageSize) {
    testutil::InProcNetwork net(2);
    testutil::InProcTransport t0(net, 0), t1(net, 1);
    Router r0(t0, Topology::kHypercube), r1(t1, Topology::kHypercube);
    const std::string bad = CheckFailureOf([&] { r0.Send(2, kMsgStop, 0, 0, nullptr, 0); });
    EXPECT_NE(bad.find("dst < size_ (2 vs. 2)"), std::string::npos) << bad;
    // A header claiming more items than the message holds.
    const uint64_t item = 1;
    r0.Send(1, kMsgStop, 0, 1, &item, sizeof item);
    std::vector<char> m;
    ASSERT_TRUE(r1.Receive(m));
    reinterpret_cast<MsgHeader*>(m.data())->count = 3;
    const std::string count = CheckFailureOf([&] { ItemsOf<uint64_t>(m); });
    EXPECT_NE(count.find("check failed: sizeof(MsgHeader) + size_t(h.count) * sizeof(T) <= m.size()"),
              std::string::npos)
        << count;
    m.pop_back();  // the size no longer what the header says
    EXPECT_THROW(ItemsOf<uint64_t>(m), CheckFailure);
}

}  // namespace
}  // namespace setmpi
