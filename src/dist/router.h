// One rank's port into the emulated hypercube: it sends the messages its roles make, along
// e-cube routes (dist/hypercube.h) one link at a time, forwards the messages that pass through it,
// and hands over those addressed to it. With Topology::kFull it sends directly instead (the
// emulation off). It counts everything the statistics report: messages and bytes per link,
// end-to-end messages, forwards, and the hops of the messages it receives.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <vector>

#include "common/util/check.h"
#include "dist/messages.h"
#include "dist/dist_settings.h"
#include "dist/transport.h"

namespace setmpi {

struct LinkCount {
    uint64_t messages = 0, bytes = 0;
};

struct RouterStats {
    uint64_t sends = 0, sendBytes = 0;        // point-to-point sends, own and forwarded
    uint64_t ownMessages = 0, ownBytes = 0;   // end-to-end messages this rank made
    uint64_t forwards = 0, forwardBytes = 0;  // messages passed on for others
    uint64_t received = 0, receivedHops = 0;  // messages for this rank, and their hops
    std::vector<uint64_t> hopHistogram;       // messages received, by hops
    std::vector<LinkCount> toRank;            // sends per neighbour rank
};

class Router {
public:
    Router(Transport& transport, Topology topology);
    int Rank() const { return rank_; }
    int Size() const { return size_; }
    Topology GetTopology() const { return topology_; }
    // Sends a message from this rank to `dst` (this rank too: then it is handed over locally).
    void Send(int dst, uint16_t type, uint32_t aux, uint32_t count, const void* items,
              size_t itemBytes, const void* tail = nullptr, size_t tailBytes = 0);
    // The next message for this rank, forwarding the others that arrived on the way.
    bool Receive(std::vector<char>& message);
    bool SendsPending() { return transport_.SendsPending(); }
    const RouterStats& Stats() const { return stats_; }
    // Called after every point-to-point send with their number so far (--fault).
    std::function<void(uint64_t)> afterSend;

private:
    void SendBytes(int dst, std::vector<char> bytes);

    Transport& transport_;
    Topology topology_;
    int rank_ = 0, size_ = 1;
    std::deque<std::vector<char>> local_;
    RouterStats stats_;
};

// The header of a received message.
inline const MsgHeader& HeaderOf(const std::vector<char>& m) {
    CHECK_GE(m.size(), sizeof(MsgHeader));
    return *reinterpret_cast<const MsgHeader*>(m.data());
}
// Its items as type T (a copy-free view: messages are built aligned). The header's count of
// them fits in the bytes received (a tail, as in object lists, may follow).
template <typename T>
const T* ItemsOf(const std::vector<char>& m) {
    const MsgHeader& h = HeaderOf(m);
    CHECK_EQ(size_t(h.bytes), m.size());
    CHECK_LE(sizeof(MsgHeader) + size_t(h.count) * sizeof(T), m.size());
    return reinterpret_cast<const T*>(m.data() + sizeof(MsgHeader));
}

}  // namespace setmpi
