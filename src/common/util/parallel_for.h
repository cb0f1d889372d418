// Work split over threads by contiguous ranges: the builds use it so that their result does
// not depend on the number of threads (each thread's range is fixed by its index, and what a
// range produces is merged in range order).
#pragma once

#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace setmpi {

// The range [begin, end) of part `t` of `parts` equal parts of n.
inline void PartRange(size_t n, int parts, int t, size_t& begin, size_t& end) {
    begin = n * size_t(t) / size_t(parts);
    end = n * size_t(t + 1) / size_t(parts);
}

// Calls f(begin, end, t) for t = 0 .. parts - 1 over equal parts of [0, n), part 0 on the
// calling thread, the others on threads of their own; returns when all are done. An exception
// in any part is rethrown here (the first part's first).
template <typename F>
void ParallelParts(size_t n, int parts, F&& f) {
    parts = std::max(1, parts);
    if (parts == 1 || n < 2) {
        f(size_t(0), n, 0);
        return;
    }
    std::vector<std::exception_ptr> errors(static_cast<size_t>(parts));
    auto run = [&](int t) {
        size_t b, e;
        PartRange(n, parts, t, b, e);
        try {
            f(b, e, t);
        } catch (...) {
            errors[size_t(t)] = std::current_exception();
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < parts; ++t) pool.emplace_back(run, t);
    run(0);
    for (auto& th : pool) th.join();
    for (const auto& e : errors) {
        if (e) std::rethrow_exception(e);
    }
}

}  // namespace setmpi
