#include "common/util/cpu_affinity.h"

#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <thread>

namespace setmpi {

int AvailableCores() {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
    return int(std::max(1u, std::thread::hardware_concurrency()));
}

int WidenToAllCores() {
    const long online = sysconf(_SC_NPROCESSORS_ONLN);
    cpu_set_t set;
    CPU_ZERO(&set);
    for (long c = 0; c < std::min<long>(online, CPU_SETSIZE); ++c) CPU_SET(int(c), &set);
    // The kernel keeps only the cores this process's cpuset allows (a container's), and
    // refuses a mask with none of them: then the binding stays as it was.
    sched_setaffinity(0, sizeof set, &set);
    return AvailableCores();
}

}  // namespace setmpi
