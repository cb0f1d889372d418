// The hit map file of interface.md (`--hits FILE.bin`): the nearest primitive and distance of
// every ray of the grid, the bit-exact check that every accelerator and rank layout agree.
//
// Layout, little-endian whatever the host:
//   offset 0   4 bytes  "HITS"
//   offset 4   int32    version, 1
//   offset 8   int32    width of the ray grid
//   offset 12  int32    height of the ray grid
//   offset 16  width*height records, row-major from the top-left, 8 bytes each:
//              int32 primitive id (-1 for a miss), float32 t (+inf for a miss)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/geometry/geometry.h"

namespace setmpi {

inline constexpr int32_t kHitsVersion = 1;
inline constexpr std::size_t kHitsHeaderBytes = 16;
inline constexpr std::size_t kHitsRecordBytes = 8;

// One record per ray of a width x height grid, row-major from the top-left.
struct HitMap {
    int width = 0;
    int height = 0;
    std::vector<int32_t> ids;  // -1 for a miss
    std::vector<float> t;      // +inf for a miss

    HitMap() = default;
    // Every ray a miss.
    HitMap(int width, int height);

    std::size_t Index(int x, int y) const {
        return static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
               static_cast<std::size_t>(x);
    }
    // A miss (invalid hit) is stored as id -1, t +inf whatever hit.t holds.
    void Set(int x, int y, const Hit& hit);
    Hit Get(int x, int y) const { return Hit{t[Index(x, y)], ids[Index(x, y)]}; }
    std::size_t Size() const {
        return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    }
};

// Through an AtomicFile. Throws RuntimeFailure "path: ..." on an I/O error, an empty grid, or when
// ids/t do not hold width*height entries; nothing is left at path then.
void WriteHits(const std::string& path, const HitMap& hits);

// Validates magic, version, a positive grid and the exact file size; throws InputError(path, 0,
// ...) on a bad file (and on a file that cannot be opened).
HitMap ReadHits(const std::string& path);

}  // namespace setmpi
