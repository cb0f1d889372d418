// The records the brick walk reads (set/bricks.h): an extent face, four of them by field, and
// the six kinds of face. Apart from the bricks because they also travel whole between ranks
// (dist/messages.h: the boxes a PU's cache asks for).
#pragma once

#include <cstdint>

namespace setmpi {

// The face of one extent perpendicular to an axis, on the slice at `pos`, in that slice's
// (u, v) axes.
struct FaceRecord {
    float pos = 0;
    float u0 = 0, u1 = 0, v0 = 0, v1 = 0;
    uint32_t primId = 0;
};

// Up to four face records of one list, by field, so a walk tests the four at once (SSE). A
// list's last block is padded with lanes that no ray crosses: pos NaN (every comparison of
// its crossing t fails) and an empty rectangle.
constexpr int kBlockLanes = 4;
struct alignas(16) FaceBlock {
    // Left unset: the builds write every lane (a record or padding), and a vector of a
    // million blocks need not be zeroed first on one thread (BuildBrickIndex's first touch of
    // them is spread over its threads).
    FaceBlock() {}
    float pos[kBlockLanes], u0[kBlockLanes], u1[kBlockLanes], v0[kBlockLanes], v1[kBlockLanes];
    uint32_t primId[kBlockLanes];
    bool Real(int lane) const { return pos[lane] == pos[lane]; }  // not padding (NaN)
    FaceRecord Record(int lane) const {
        return FaceRecord{pos[lane], u0[lane], u1[lane], v0[lane], v1[lane], primId[lane]};
    }
};

// The kinds of face, kind = 2 * axis + (upper face ? 1 : 0).
constexpr int kFaceKinds = 6;

}  // namespace setmpi
