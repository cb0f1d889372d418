#include "dist/router.h"

#include <cstring>

#include "common/util/check.h"
#include "dist/hypercube.h"

namespace setmpi {

const char* MsgTypeName(uint16_t type) {
    switch (type) {
        case kMsgWorkRequest: return "work request";
        case kMsgWork: return "work";
        case kMsgListRequest: return "object-list request";
        case kMsgControllerRequest: return "object-list request to the controller";
        case kMsgListReply: return "object lists";
        case kMsgResults: return "results";
        case kMsgStop: return "stop";
        case kMsgBoxRequest: return "box request";
        case kMsgBoxReply: return "boxes";
        case kMsgBandResults: return "band results";
        case kMsgTestJob: return "intersection tests";
        case kMsgTestResult: return "nearest hit of intersection tests";
        default: return "unknown";
    }
}

Router::Router(Transport& transport, Topology topology)
    : transport_(transport), topology_(topology), rank_(transport.Rank()), size_(transport.Size()) {
    stats_.toRank.resize(size_t(size_));
    stats_.hopHistogram.resize(size_t(CubeDimension(size_) + 1), 0);
}

void Router::Send(int dst, uint16_t type, uint32_t aux, uint32_t count, const void* items,
                  size_t itemBytes, const void* tail, size_t tailBytes) {
    CHECK_GE(dst, 0);
    CHECK_LT(dst, size_);
    CHECK(items != nullptr || itemBytes == 0);
    MsgHeader h;
    h.type = type;
    h.src = rank_;
    h.dst = dst;
    h.count = count;
    h.aux = aux;
    h.bytes = uint32_t(sizeof h + itemBytes + tailBytes);
    std::vector<char> bytes(h.bytes);
    std::memcpy(bytes.data(), &h, sizeof h);
    if (itemBytes) std::memcpy(bytes.data() + sizeof h, items, itemBytes);
    if (tailBytes) std::memcpy(bytes.data() + sizeof h + itemBytes, tail, tailBytes);
    if (dst == rank_) {
        local_.push_back(std::move(bytes));
        return;
    }
    ++stats_.ownMessages;
    stats_.ownBytes += h.bytes;
    SendBytes(dst, std::move(bytes));
}

void Router::SendBytes(int dst, std::vector<char> bytes) {
    const int to = topology_ == Topology::kFull ? dst : NextHop(rank_, dst);
    // On the hypercube a message only ever crosses a link to a neighbour (e-cube routing).
    CHECK_NE(to, rank_);
    CHECK_GE(to, 0);
    CHECK_LT(to, size_);
    if (topology_ != Topology::kFull) CHECK_EQ(Distance(rank_, to), 1);
    const size_t n = bytes.size();
    CHECK_EQ(size_t(reinterpret_cast<const MsgHeader*>(bytes.data())->bytes), n);
    transport_.Send(to, std::move(bytes));
    ++stats_.sends;
    stats_.sendBytes += n;
    ++stats_.toRank[size_t(to)].messages;
    stats_.toRank[size_t(to)].bytes += n;
    if (afterSend) afterSend(stats_.sends);
}

bool Router::Receive(std::vector<char>& message) {
    if (!local_.empty()) {
        message = std::move(local_.front());
        local_.pop_front();
        return true;
    }
    while (transport_.Receive(message)) {
        CHECK_GE(message.size(), sizeof(MsgHeader));
        MsgHeader& h = *reinterpret_cast<MsgHeader*>(message.data());
        CHECK_EQ(size_t(h.bytes), message.size());
        CHECK_GE(h.dst, 0);
        CHECK_LT(h.dst, size_);
        ++h.hops;
        if (h.dst == rank_) {
            ++stats_.received;
            stats_.receivedHops += h.hops;
            if (h.hops < stats_.hopHistogram.size()) ++stats_.hopHistogram[h.hops];
            return true;
        }
        ++stats_.forwards;
        stats_.forwardBytes += message.size();
        SendBytes(h.dst, std::move(message));
    }
    return false;
}

}  // namespace setmpi
