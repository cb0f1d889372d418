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

// Where a block's rectangles are measured from, along one axis: a coarse box's span (with a
// slack beyond each side) in 65535 steps. A stored rectangle edge q stands for lo + q * step,
// rounded outward when written (QuantizeLow, QuantizeHigh): the rectangle a walk tests holds
// the face's, so it accepts every crossing the face's own rectangle accepts, and the few more
// it accepts only cost a test the object's own intersection answers. An edge beyond the span
// is held at the span's side: the rays reading the box's lists are inside the box up to a
// rounding, far less than the slack, so they never reach past it (set/brick_walk.h).
struct QuantAxis {
    float lo = 0, step = 0;
    float inv = 0;  // about 1 / step: where the writer starts looking for an edge's q
    // The one expression the walks and the writer evaluate (-ffp-contract=off: no fused
    // multiply-add in one place and not in another).
    float Value(uint32_t q) const { return lo + float(q) * step; }
};
constexpr uint32_t kQuantMax = 65535;
// Over [lo, hi]: Value(0) == lo and Value(kQuantMax) >= hi.
QuantAxis MakeQuantAxis(float lo, float hi);
// The greatest q whose value is at most x (0 if none), and the least whose value is at
// least x (kQuantMax if none).
uint16_t QuantizeLow(const QuantAxis& axis, float x);
uint16_t QuantizeHigh(const QuantAxis& axis, float x);

// Up to four face records of one list, by field, so a walk tests the four at once (SSE): a
// cache line. A list's last block is padded with lanes that no ray crosses: pos NaN (every
// comparison of its crossing t fails) and an empty rectangle. The rectangles are quantized on
// the frame of the coarse box whose list holds the block (QuantAxis, BrickIndex::Fine).
constexpr int kBlockLanes = 4;
struct alignas(64) FaceBlock {
    // Left unset: the builds write every lane (a record or padding), and a vector of a
    // million blocks need not be zeroed first on one thread (BuildBrickIndex's first touch of
    // them is spread over its threads).
    FaceBlock() {}
    float pos[kBlockLanes];
    uint16_t u0[kBlockLanes], u1[kBlockLanes];  // one 16-byte load: u0 then u1
    uint16_t v0[kBlockLanes], v1[kBlockLanes];
    uint32_t primId[kBlockLanes];
    bool Real(int lane) const { return pos[lane] == pos[lane]; }  // not padding (NaN)
    // The record as the walks test it (its rectangle as quantized), on the frame's u and v.
    FaceRecord Record(int lane, const QuantAxis& u, const QuantAxis& v) const {
        return FaceRecord{pos[lane],      u.Value(u0[lane]), u.Value(u1[lane]),
                          v.Value(v0[lane]), v.Value(v1[lane]), primId[lane]};
    }
};
static_assert(sizeof(FaceBlock) == 64);

// The kinds of face, kind = 2 * axis + (upper face ? 1 : 0).
constexpr int kFaceKinds = 6;

}  // namespace setmpi
