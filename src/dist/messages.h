// Every message of the distributed run (issue 5, dissertation 8.3), as plain structs with
// fixed-width fields. A message is a MsgHeader followed by `count` items of its type (and,
// for a reply, the candidates of its entries). Messages travel between hypercube neighbours
// only; a Router forwards those addressed further on (e-cube routing, dist/hypercube.h).
#pragma once

#include <cstdint>
#include <type_traits>

#include "common/set/face_block.h"

namespace setmpi {

enum MsgType : uint16_t {
    kMsgWorkRequest = 1,  // PU -> host: "P is available" for `aux` more start rays (on demand)
    kMsgWork,             // host -> PU: `count` WorkRange, start rays to trace
    kMsgListRequest,      // PU (or the controller for it) -> AU: `count` ListRequest; aux = the PU's rank
    kMsgControllerRequest,  // PU -> object controller: `count` ListRequest; aux = the AU's rank
    kMsgListReply,        // AU -> PU: `count` ReplyEntry, then every entry's candidates in order
    kMsgResults,          // PU -> host: `count` PointResult, finished start rays
    kMsgStop,             // host -> every rank: all start rays are in, stop
    kMsgBoxRequest,       // PU -> AU (--cache-cells): `count` BoxRequest, cells to send whole
    kMsgBoxReply,         // AU -> PU: `count` BoxReplyEntry, then every box's FaceBlocks in order
    kMsgBandResults,      // cached PU -> host: one BandResults, then `count` points' fields
    kMsgTestJob,          // PU -> a PU of its intersection group (--intersect-tree): one
                          // TestJob, then its share of the candidates
    kMsgTestResult,       // PU -> its parent in the group's reduction tree: one TestResult
};

const char* MsgTypeName(uint16_t type);

struct MsgHeader {
    uint16_t type = 0;
    uint16_t hops = 0;  // links crossed so far
    int32_t src = 0;    // the rank that made the message
    int32_t dst = 0;    // the rank it is for
    uint32_t count = 0; // items after the header
    uint32_t aux = 0;   // per type (see MsgType)
    uint32_t bytes = 0; // the whole message, header included
};

// Grid points [first, first + count) of the ray grid, row-major: start rays.
struct WorkRange {
    uint32_t first = 0, count = 0;
};

// <ray, window>: the objects whose extent faces on the AU's slices the ray crosses in
// [ta, tb] (AuStore::Collect). `ticket` names the PU's waiting ray.
struct ListRequest {
    uint32_t ticket = 0;
    float o[3] = {0, 0, 0}, d[3] = {0, 0, 0};
    float ta = 0, tb = 0;
    uint32_t flags = 0;  // kRequestBricks
};
constexpr uint32_t kRequestBricks = 1;

// An object whose extent face the ray crosses at t: the items after a reply's entries.
struct Candidate {
    uint32_t primId = 0;
    float t = 0;
};

struct ReplyEntry {
    uint32_t ticket = 0;
    uint32_t nCandidates = 0;
    uint32_t steps = 0;  // boxes (or faces) the AU walked for it
};

// --cache-cells: a PU asks for the whole contents of one of an AU's boxes (its cells: the
// faces of every kind), to keep in its cache and walk itself.
struct BoxRequest {
    uint32_t ticket = 0;
    uint32_t box = 0;
};

struct BoxReplyEntry {
    uint32_t ticket = 0;
    uint32_t box = 0;
    uint32_t start[kFaceKinds + 1] = {};  // offsets of the kinds into the box's blocks
};

// One finished start ray (grid point k) with what the host stores of it.
struct PointResult {
    uint32_t k = 0;
    int32_t primId = -1;
    float t = 0, cosine = 0;
    float color[3] = {0, 0, 0};
    float cost[3] = {0, 0, 0};
    int32_t firstAu = -1;  // the AU that sent the eye ray's first object list (--aov cost)
    uint32_t rays = 0;     // rays its tree traced (the host's end-of-run check)
};

// Finished start rays of the cached scheme, whose PUs trace bands of consecutive grid points:
// points first .. first + count - 1 (count in the header). With runs 0, their fields one array
// after the other (ids, t, cosine, colour as three floats a point, and with hasCost the cost
// likewise): 24 bytes a point (36 with --aov cost), where a PointResult takes 48. With runs > 0,
// `runs` records of equal consecutive points instead, each a uint32 length and then one point's
// fields in the same order (28 or 40 bytes): what a PU sends when that is smaller, as where the
// background fills the band.
struct BandResults {
    uint32_t first = 0;
    uint32_t rays = 0;     // rays the points' trees traced (the host's end-of-run check)
    uint32_t hasCost = 0;
    uint32_t runs = 0;
};
constexpr size_t BandPointBytes(bool hasCost) {
    return sizeof(int32_t) + 2 * sizeof(float) + 3 * sizeof(float) + (hasCost ? 3 * sizeof(float) : 0);
}
constexpr size_t BandRunBytes(bool hasCost) { return sizeof(uint32_t) + BandPointBytes(hasCost); }

// --intersect-tree (dissertation 8.6): one ray's share of a window's candidates for a PU of the
// asking PU's group (the subcube of the `bits` low rank bits around `root`) to test, and the
// nearest hit (any hit with anyHit) of a subtree of the group, reduced toward the root along
// the subcube's links. `ticket` names the root's waiting walk.
struct TestJob {
    uint32_t ticket = 0;
    int32_t root = 0;
    uint32_t bits = 0;
    uint32_t nCandidates = 0;
    float o[3] = {0, 0, 0}, d[3] = {0, 0, 0};
    float tMin = 0, tMax = 0;
    uint32_t anyHit = 0, shadow = 0;
};

struct TestResult {
    uint32_t ticket = 0;
    int32_t root = 0;
    float t = 0;
    int32_t primId = -1;
};

static_assert(std::is_trivially_copyable_v<MsgHeader>);
static_assert(std::is_trivially_copyable_v<TestJob>);
static_assert(std::is_trivially_copyable_v<TestResult>);
static_assert(std::is_trivially_copyable_v<BandResults>);
static_assert(std::is_trivially_copyable_v<WorkRange>);
static_assert(std::is_trivially_copyable_v<ListRequest>);
static_assert(std::is_trivially_copyable_v<ReplyEntry>);
static_assert(std::is_trivially_copyable_v<Candidate>);
static_assert(std::is_trivially_copyable_v<PointResult>);
static_assert(std::is_trivially_copyable_v<BoxRequest>);
static_assert(std::is_trivially_copyable_v<BoxReplyEntry>);
static_assert(std::is_trivially_copyable_v<FaceBlock>);

}  // namespace setmpi
