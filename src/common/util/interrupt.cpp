#include "common/util/interrupt.h"

namespace setmpi {

std::atomic<bool>& InterruptFlag() {
    static std::atomic<bool> flag{false};
    return flag;
}

}  // namespace setmpi
