// A Transport over queues in one process, for running every rank's Node in a unit test.
#pragma once

#include <deque>
#include <vector>

#include "dist/transport.h"

namespace setmpi::testutil {

// The shared mailboxes of `size` ranks.
struct InProcNetwork {
    explicit InProcNetwork(int size) : inbox(size_t(size)) {}
    std::vector<std::deque<std::vector<char>>> inbox;
    uint64_t sends = 0;
};

class InProcTransport : public Transport {
public:
    InProcTransport(InProcNetwork& net, int rank) : net_(net), rank_(rank) {}
    int Rank() const override { return rank_; }
    int Size() const override { return int(net_.inbox.size()); }
    void Send(int to, std::vector<char> bytes) override {
        net_.inbox.at(size_t(to)).push_back(std::move(bytes));
        ++net_.sends;
    }
    bool Receive(std::vector<char>& bytes) override {
        auto& q = net_.inbox[size_t(rank_)];
        if (q.empty()) return false;
        bytes = std::move(q.front());
        q.pop_front();
        return true;
    }
    bool SendsPending() override { return false; }

private:
    InProcNetwork& net_;
    int rank_;
};

}  // namespace setmpi::testutil
