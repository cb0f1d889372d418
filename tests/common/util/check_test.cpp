// The invariant checks: a failing CHECK names the expression, both values and file:line.
#include "common/util/check.h"

#include <gtest/gtest.h>

#include <string>

#include "support/check_failure.h"

namespace setmpi {
namespace {

using testutil::CheckFailureOf;

TEST(Check, PassingChecksDoNothing) {
    int calls = 0;
    auto once = [&] { return ++calls; };
    CHECK(once() == 1);
    CHECK_EQ(once(), 2);  // each operand evaluated once
    CHECK_NE(1, 2);
    CHECK_LT(1, 2);
    CHECK_LE(2, 2);
    CHECK_GT(3u, 2u);
    CHECK_GE(3.0, 3.0);
    EXPECT_EQ(calls, 2);
}

TEST(Check, FailingCheckNamesExpressionAndPlace) {
    const std::string m = CheckFailureOf([] {
        const bool sorted = false;
        CHECK(sorted);
    });
    EXPECT_NE(m.find("check failed: sorted"), std::string::npos) << m;
    EXPECT_NE(m.find("check_test.cpp:"), std::string::npos) << m;
}

TEST(Check, FailingComparisonPrintsBothValues) {
    const std::string m = CheckFailureOf([] {
        const int destination = 9, nRanks = 8;
        CHECK_LT(destination, nRanks);
    });
    EXPECT_NE(m.find("destination < nRanks (9 vs. 8)"), std::string::npos) << m;
    const std::string eq = CheckFailureOf([] {
        const uint8_t axis = 3;
        CHECK_EQ(axis, 2);
    });
    EXPECT_NE(eq.find("axis == 2 (3 vs. 2)"), std::string::npos) << eq;  // a number, not a char
}

TEST(Check, FailureIsARuntimeFailure) {
    // main() maps RuntimeFailure to exit code 1.
    EXPECT_THROW(CHECK_GE(1, 2), RuntimeFailure);
    EXPECT_THROW(CHECK_NE(1, 1), CheckFailure);
    EXPECT_THROW(CHECK_GT(1, 1), CheckFailure);
    EXPECT_THROW(CHECK_LE(2, 1), CheckFailure);
}

TEST(Check, DchecksFollowTheBuild) {
    int evaluated = 0;
    auto touch = [&] { return ++evaluated; };
    if constexpr (kDchecksOn) {
        EXPECT_THROW(DCHECK_EQ(touch(), 0), CheckFailure);
        EXPECT_EQ(evaluated, 1);
    } else {
        DCHECK_EQ(touch(), 0);  // compiled out: not even evaluated
        DCHECK(false);
        EXPECT_EQ(evaluated, 0);
    }
}

}  // namespace
}  // namespace setmpi
