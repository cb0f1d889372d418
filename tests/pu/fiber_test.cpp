// Fibers (src/pu/fiber.cpp): bodies interleave at Yield and keep their own stacks; finished
// fibers restart; exceptions reach the resumer; floating-point state survives the switches;
// prefetching a fiber's stack changes nothing.
#include "pu/fiber.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace setmpi {
namespace {

// Deep recursion with locals on the fiber's stack, yielding at every level.
double Recurse(int depth, std::vector<int>& log, int id) {
    volatile double local[64];
    for (int i = 0; i < 64; ++i) local[i] = depth * 0.5 + i;
    log.push_back(id * 1000 + depth);
    Fiber::Yield();
    const double below = depth > 0 ? Recurse(depth - 1, log, id) : 0.0;
    return below + local[depth % 64];
}

TEST(Fiber, InterleaveAndKeepTheirStacks) {
    std::vector<int> log;
    Fiber a(64 * 1024), b(64 * 1024);
    double ra = 0, rb = 0;
    a.Start([&] { ra = Recurse(20, log, 1); });
    b.Start([&] { rb = Recurse(10, log, 2); });
    int rounds = 0;
    while (!a.Finished() || !b.Finished()) {
        if (!a.Finished()) a.Resume();
        if (!b.Finished()) b.Resume();
        ++rounds;
    }
    // Each level yields once: the two bodies took turns.
    ASSERT_GE(log.size(), 4u);
    EXPECT_EQ(log[0], 1020);
    EXPECT_EQ(log[1], 2010);
    EXPECT_EQ(log[2], 1019);
    EXPECT_EQ(log[3], 2009);
    double expectA = 0, expectB = 0;
    for (int d = 0; d <= 20; ++d) expectA += d * 0.5 + d % 64;
    for (int d = 0; d <= 10; ++d) expectB += d * 0.5 + d % 64;
    EXPECT_EQ(ra, expectA);
    EXPECT_EQ(rb, expectB);
    EXPECT_EQ(rounds, 22);
    // A finished fiber takes a new body.
    int ran = 0;
    a.Start([&] { ++ran; Fiber::Yield(); ++ran; });
    a.Resume();
    EXPECT_EQ(ran, 1);
    EXPECT_EQ(Fiber::Current(), nullptr);
    a.Resume();
    EXPECT_EQ(ran, 2);
    EXPECT_TRUE(a.Finished());
}

// Prefetch is only a hint to the caches: in every state of a fiber (never started,
// suspended deep in a recursion, finished) it must leave the fiber's stack and result as
// they were, including asking for more bytes than the stack holds above its pointer.
TEST(Fiber, PrefetchInEveryStateChangesNothing) {
    std::vector<int> withLog, withoutLog;
    double with = 0, without = 0;
    Fiber a(64 * 1024), b(64 * 1024);
    a.Prefetch(2048);
    a.Start([&] { with = Recurse(12, withLog, 1); });
    b.Start([&] { without = Recurse(12, withoutLog, 1); });
    while (!a.Finished()) {
        a.Prefetch(2048);
        a.Prefetch(1 << 20);
        a.Resume();
    }
    while (!b.Finished()) b.Resume();
    a.Prefetch(2048);
    EXPECT_EQ(with, without);
    EXPECT_EQ(withLog, withoutLog);
}

TEST(Fiber, ExceptionsReachTheResumer) {
    Fiber f(64 * 1024);
    f.Start([] {
        Fiber::Yield();
        throw std::runtime_error("from the fiber");
    });
    f.Resume();
    EXPECT_FALSE(f.Finished());
    try {
        f.Resume();
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_EQ(std::string(e.what()), "from the fiber");
    }
    EXPECT_TRUE(f.Finished());
    EXPECT_THROW(Fiber::Yield(), std::logic_error);  // not inside a fiber
}

TEST(Fiber, FloatingPointAcrossSwitches) {
    Fiber f(64 * 1024);
    float x = 1.0f;
    f.Start([&] {
        for (int i = 0; i < 100; ++i) {
            x = std::sqrt(x * 3.0f + 1.0f);
            Fiber::Yield();
        }
    });
    float y = 1.0f;
    while (!f.Finished()) {
        f.Resume();
        y = std::sqrt(y * 3.0f + 1.0f);
    }
    EXPECT_EQ(x, y);
}

// Many fibers share one run stack (the assembly switch copies each one's frames out and back
// in): a frame's address, taken before a yield, still holds the fiber's own value after the
// others have run, whatever their depths; and resumed in another order than started.
// Yields five times at `depth` more frames down, adding one through `where` after each.
void YieldAtDepth(int depth, volatile long* where) {
    volatile long pad[32];
    pad[0] = depth;
    if (depth > 0) {
        YieldAtDepth(depth - 1, where);
        *where = *where + pad[0] - depth;  // pad survived the yields below: adds 0
        return;
    }
    for (int round = 0; round < 5; ++round) {
        Fiber::Yield();
        *where = *where + 1;
    }
}

TEST(Fiber, FramesKeepTheirAddressesAndValues) {
    constexpr int kFibers = 32;
    std::vector<std::unique_ptr<Fiber>> fibers;
    std::vector<long> seen(kFibers, -1);
    for (int i = 0; i < kFibers; ++i) {
        fibers.push_back(std::make_unique<Fiber>(64 * 1024));
        fibers.back()->Start([i, &seen] {
            volatile long mine[16];
            for (auto& x : mine) x = 1000 * i;
            // Through an address taken before the yields, at one of five stack depths.
            YieldAtDepth(i % 5, &mine[3]);
            seen[size_t(i)] = mine[3] + mine[0];
        });
    }
    for (int round = 0; round <= 5; ++round) {
        for (int i = kFibers - 1; i >= 0; --i) fibers[size_t(i)]->Resume();  // reversed
    }
    for (int i = 0; i < kFibers; ++i) {
        EXPECT_TRUE(fibers[size_t(i)]->Finished());
        EXPECT_EQ(seen[size_t(i)], 2000 * i + 5) << "fiber " << i;
    }
}

#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
// With one run stack a fiber cannot resume another: it would overwrite its own frames.
TEST(Fiber, ResumingFromInsideAFiberIsRefused) {
    Fiber outer(64 * 1024), inner(64 * 1024);
    bool refused = false;
    inner.Start([] {});
    outer.Start([&] {
        try {
            inner.Resume();
        } catch (const std::logic_error&) {
            refused = true;
        }
    });
    outer.Resume();
    EXPECT_TRUE(refused);
    EXPECT_TRUE(outer.Finished());
    inner.Resume();
    EXPECT_TRUE(inner.Finished());
}
#endif

}  // namespace
}  // namespace setmpi
