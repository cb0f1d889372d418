// Which rank plays which role in a distributed run (dissertation 8.3, 8.3.7): rank 0 is the
// host (the cube manager); with split roles the other ranks are auxiliary units (AUs),
// processor units (PUs) and, with --controller rank, the object controller; with merged roles
// every rank is both PU and AU. Impossible layouts are refused with what would work.
#pragma once

#include <string>
#include <vector>

#include "dist/dist_settings.h"

namespace setmpi {

enum RoleBits : unsigned { kRoleHost = 1, kRolePu = 2, kRoleAu = 4, kRoleController = 8 };

struct RankLayout {
    int size = 1;
    std::vector<unsigned> roles;  // per rank, RoleBits
    std::vector<int> pus;         // PU ranks, ascending
    std::vector<int> aus;         // AU ranks: AU number i is rank aus[i]
    std::vector<int> auIndex;     // per rank: its AU number, or -1
    int controller = -1;          // the rank of the object controller (-1: replicated)

    // Throws UsageError (exit 2) naming what would work.
    static RankLayout Make(int size, const DistributedOptions& options);
    std::string RoleName(int rank) const;  // "host", "PU", "AU", "PU+AU", "host+PU+AU", ...
    // "0 host, 1 AU, 2 AU, 3 PU, ..."
    std::string Describe() const;
    // The ranks `senders` that `receiver` waits on, with the ranks their messages pass through
    // on the way (the e-cube route with Topology::kHypercube), so a watchdog names every rank
    // that may have stopped: "1 (AU) via 3 (PU), 2 (AU)".
    std::string DescribeSenders(const std::vector<int>& senders, int receiver,
                                Topology topology) const;
    // --intersect-tree: the dimension j <= maxBits of the largest subcube of ranks around
    // `rank` (those sharing its rank bits above the j low ones) in which every rank is a PU;
    // 0 when its neighbour across bit 0 is none.
    int PuSubcubeBits(int rank, int maxBits) const;
};

}  // namespace setmpi
