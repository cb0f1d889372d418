// The flag a SIGINT sets: long loops poll it and stop cleanly, so Ctrl-C leaves no partial file.
#pragma once

#include <atomic>

namespace setmpi {

std::atomic<bool>& InterruptFlag();
inline bool Interrupted() { return InterruptFlag().load(std::memory_order_relaxed); }

}  // namespace setmpi
