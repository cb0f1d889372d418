// libFuzzer target for the NFF parser: any input must give a scene or an InputError. Anything
// else (another exception, a crash, a sanitizer report, a hang) is a bug. See README.md.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "common/util/errors.h"
#include "common/scene/loaders.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        setmpi::ParseNff(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.nff");
    } catch (const setmpi::InputError&) {
        // Rejected input is the expected outcome for most mutations.
    }
    return 0;
}
