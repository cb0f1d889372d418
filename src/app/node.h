// One rank of the distributed run: the roles it plays (host, PU, AU, object controller) over
// its Router. A step receives every message that has arrived and hands each to its role
// ("receive, decode, handle"), then lets each role work. Every rank runs one, whatever its
// roles, so it lives with the program: the same step runs under MPI (app/rank_loop.h) and,
// over queues, inside a unit test.
#pragma once

#include <string>
#include <vector>

#include "au/au_role.h"
#include "host/host_role.h"
#include "pu/cached_pu.h"
#include "pu/pu_role.h"
#include "dist/rank_layout.h"
#include "dist/router.h"

namespace setmpi {

class Node {
public:
    Node(Router& router, const RankLayout& layout, HostRole* host, PuRole* pu, AuRole* au,
         CachedPu* cachedPu = nullptr)
        : router_(router), layout_(layout), host_(host), pu_(pu), au_(au), cachedPu_(cachedPu) {}
    // Returns whether anything arrived or was done.
    bool Step();
    // Takes in and hands on the messages that have arrived, and no more (a PU's renderer
    // calls it while it traces a band).
    void Poll();
    bool Stopped() const { return stopped_; }
    // What this rank is waiting for, naming the ranks and roles it waits on ("" if nothing).
    std::string WaitingFor() const;
    uint64_t Forwarded() const { return forwardedForController_; }

private:
    void Dispatch(std::vector<char> message);

    Router& router_;
    const RankLayout& layout_;
    HostRole* host_;
    PuRole* pu_;
    AuRole* au_;
    CachedPu* cachedPu_;  // --scheme cached: the PU, instead of pu_
    bool stopped_ = false;
    uint64_t forwardedForController_ = 0;
};

}  // namespace setmpi
