// The interface every acceleration structure implements (classical, octree, SET), and the
// per-thread context that holds its mailbox and counters.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/geometry/geometry.h"
#include "common/geometry/scene.h"

namespace setmpi {

// Counters of one thread's tracing work; summed over threads and ranks at the end.
struct TraceCounters {
    uint64_t rays = 0;
    uint64_t attempted = 0;      // iAtt: ray-primitive tests actually made
    uint64_t avoided = 0;        // iAvd: repeats skipped by the mailbox
    uint64_t testHits = 0;       // tests that found an intersection inside the ray's interval
    uint64_t steps = 0;          // traversal steps (octree leaves, SET slices)
    uint64_t skippedByMarks = 0; // candidates dropped by marks (SET)
    uint64_t blankJumps = 0;     // SET: blank volumes bypassed (5.5.3)
    uint64_t skippedSlices = 0;  // SET: crossings of empty cells skipped
    uint64_t rejectedByFace = 0; // SET: listed in the cell, but the crossing misses the face
    uint64_t cellLevels = 0;     // SET slice walk, --cell-store quadtree: quadtree levels descended

    TraceCounters& operator+=(const TraceCounters& o) {
        rays += o.rays;
        attempted += o.attempted;
        avoided += o.avoided;
        testHits += o.testHits;
        steps += o.steps;
        skippedByMarks += o.skippedByMarks;
        blankJumps += o.blankJumps;
        skippedSlices += o.skippedSlices;
        rejectedByFace += o.rejectedByFace;
        cellLevels += o.cellLevels;
        return *this;
    }
};

// Mutable per-thread state: mailbox stamps (5.5.2) and counters. One per worker thread.
struct TraceContext {
    TraceCounters counters;
    std::vector<uint32_t> mailbox;  // last ray stamp that tested each primitive id
    uint32_t stamp = 0;
    // When set, an accelerator describes its walk here, one event a line (--trace-pixel).
    std::string* walkLog = nullptr;

    // The mailbox of a packet of rays (set/packets/walk.h): per primitive id, the packet that last
    // met it and which of that packet's rays did, by bit (side by side: one cache line to
    // read). Sized at a packet's first use.
    struct PacketMark {
        uint32_t stamp = 0;
        uint16_t rays = 0;
    };
    std::vector<PacketMark> packetMarks;
    uint32_t packetStamp = 0;

    // --repeat-check unmark (set/unmark.h): this thread's scratch copy of the slices' object
    // lists, the index it copies (unmarkIndex: its serial number, 0 for none), and what the
    // current ray deleted from it.
    std::vector<uint32_t> unmarkLists;
    std::vector<uint32_t> unmarkedIds;
    uint64_t unmarkIndex = 0;
    // --repeat-check unmark: the current ray's Initial_List, gathered once each.
    std::vector<uint32_t> initialList;

    explicit TraceContext(size_t nPrims = 0) : mailbox(nPrims, 0) {}
    // Starts a new packet for its mailbox.
    void NextPacket() {
        if (packetMarks.size() != mailbox.size()) packetMarks.assign(mailbox.size(), PacketMark{});
        if (++packetStamp == 0) {
            std::fill(packetMarks.begin(), packetMarks.end(), PacketMark{});
            packetStamp = 1;
        }
    }
    // Whether ray `lane` of the current packet meets primitive `id` for the first time;
    // records that it has.
    bool FirstInPacket(uint32_t id, int lane) {
        PacketMark& mark = packetMarks[id];
        if (mark.stamp != packetStamp) mark = PacketMark{packetStamp, 0};
        const uint16_t bit = uint16_t(1u << lane);
        if (mark.rays & bit) return false;
        mark.rays = uint16_t(mark.rays | bit);
        return true;
    }
    // Starts a new ray for mailboxing; clears the stamps when the counter wraps. Called by the
    // accelerator that mailboxes, once per query.
    void NextRay() {
        if (++stamp == 0) {
            std::fill(mailbox.begin(), mailbox.end(), 0u);
            stamp = 1;
        }
    }
};

class Accelerator {
public:
    virtual ~Accelerator() = default;
    virtual std::string Name() const = 0;
    // Nearest hit in ray.t (ties to the lower id); an invalid Hit for a miss.
    virtual Hit Intersect(const Ray& ray, TraceContext& ctx) const = 0;
    // Nearest hits of n rays, into hits[0..n). One by one here; SET walks coherent rays
    // (a tile of eye rays) together, in packets.
    virtual void IntersectMany(const Ray* rays, size_t n, TraceContext& ctx, Hit* hits) const {
        for (size_t i = 0; i < n; ++i) hits[i] = Intersect(rays[i], ctx);
    }
    // Any-hit answers for n rays given together as coherent (a tile's shadow rays toward one
    // light), into occluded[0..n). One by one here; SET walks them in packets.
    virtual void OccludedCoherent(const Ray* rays, size_t n, TraceContext& ctx,
                                  bool* occluded) const {
        for (size_t i = 0; i < n; ++i) occluded[i] = Occluded(rays[i], ctx);
    }
    // Whether IntersectMany and OccludedCoherent gain from coherent rays given together: the
    // renderer then hands them its eye rays and their shadow rays by tiles.
    virtual bool TracesPackets() const { return false; }
    // Any hit in ray.t (shadow rays).
    virtual bool Occluded(const Ray& ray, TraceContext& ctx) const = 0;
    // Occluded for each of n rays (the shadow rays of one hit point), into occluded[0..n).
    // One by one here; the distributed PU walks them together, so their object lists travel
    // in the same rounds of messages and the tree waits once a round, not once a ray.
    virtual void OccludedMany(const Ray* rays, size_t n, TraceContext& ctx, bool* occluded) const {
        for (size_t i = 0; i < n; ++i) occluded[i] = Occluded(rays[i], ctx);
    }
    // Bytes of the structure beyond the scene itself.
    virtual size_t Bytes() const = 0;
};

}  // namespace setmpi
