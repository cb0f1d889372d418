// The message a failing CHECK (common/util/check.h) gives, for the tests that make one fail.
#pragma once

#include <functional>
#include <string>

#include "common/util/check.h"

namespace setmpi::testutil {

// The message of the CheckFailure that `f` throws; empty when it throws none.
inline std::string CheckFailureOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const CheckFailure& e) {
        return e.what();
    }
    return "";
}

}  // namespace setmpi::testutil
