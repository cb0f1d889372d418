#include "dist/rank_layout.h"

#include <algorithm>

#include "common/util/check.h"
#include "common/util/errors.h"
#include "dist/hypercube.h"

namespace setmpi {

RankLayout RankLayout::Make(int size, const DistributedOptions& o) {
    if (!IsPowerOfTwo(size)) {
        int lo = 1;
        while (lo * 2 < size) lo *= 2;
        throw UsageError("mpirun -np " + std::to_string(size) +
                         ": the ranks form a hypercube, so their number must be a power of two "
                         "(try -np " + std::to_string(lo) + " or -np " + std::to_string(2 * lo) + ")");
    }
    RankLayout l;
    l.size = size;
    l.roles.assign(size_t(size), 0);
    l.auIndex.assign(size_t(size), -1);
    l.roles[0] = kRoleHost;
    if (o.roles == Roles::kMerged) {
        if (o.aus != 0) throw UsageError("--au chooses the AUs of split roles; with --roles merged every rank is an AU");
        if (o.controller == Controller::kRank) {
            throw UsageError("--controller rank needs a rank of its own: use --roles split, or "
                             "--controller replicated or host");
        }
        for (int r = 0; r < size; ++r) {
            l.roles[size_t(r)] |= kRolePu | kRoleAu;
            l.pus.push_back(r);
            l.auIndex[size_t(r)] = int(l.aus.size());
            l.aus.push_back(r);
        }
    } else {
        const int extra = o.controller == Controller::kRank ? 1 : 0;
        const int minSize = 3 + extra;
        if (size < minSize) {
            throw UsageError("split roles need a host, a PU and an AU" +
                             std::string(extra ? " and the controller's rank" : "") + ": -np " +
                             std::to_string(size) + " is too few (use -np " +
                             std::to_string(extra ? 8 : 4) + " or more, or --roles merged)");
        }
        const int others = size - 1 - extra;
        // One AU per 8 ranks by default: each window of a ray is walked by every AU holding
        // slices it crosses, so fewer AUs duplicate less walking (docs/performance.md: on 2
        // cores, np 8 with 1 AU is 1.1-1.3x faster than with 3); a cluster wants more.
        const int nAus = o.aus > 0 ? o.aus : std::max(1, std::min(others - 1, size / 8));
        if (nAus > others - 1) {
            throw UsageError("--au " + std::to_string(nAus) + " leaves no PU among the " +
                             std::to_string(size - 1) + " ranks after the host" +
                             (extra ? " and the controller" : "") + ": use --au 1 to --au " +
                             std::to_string(others - 1));
        }
        // AUs first among the odd ranks (bit parity): in a hypercube every link joins an
        // even and an odd rank, so the PUs, the even ranks, then sit next to AUs.
        std::vector<int> order;
        for (int r = 1; r < size; ++r) order.push_back(r);
        std::stable_sort(order.begin(), order.end(), [](int a, int b) {
            return (__builtin_popcount(unsigned(a)) & 1) > (__builtin_popcount(unsigned(b)) & 1);
        });
        for (int r : order) {
            if (int(l.aus.size()) < nAus) {
                l.roles[size_t(r)] |= kRoleAu;
                l.auIndex[size_t(r)] = int(l.aus.size());
                l.aus.push_back(r);
            } else if (extra && l.controller < 0) {
                l.roles[size_t(r)] |= kRoleController;
                l.controller = r;
            } else {
                l.roles[size_t(r)] |= kRolePu;
                l.pus.push_back(r);
            }
        }
        std::sort(l.pus.begin(), l.pus.end());
    }
    if (o.controller == Controller::kHost) {
        l.controller = 0;
        l.roles[0] |= kRoleController;
    }
    // Every layout has a PU and an AU, and AU number i is rank aus[i] both ways round.
    CHECK(!l.pus.empty());
    CHECK(!l.aus.empty());
    for (size_t i = 0; i < l.aus.size(); ++i) CHECK_EQ(l.auIndex[size_t(l.aus[i])], int(i));
    return l;
}

std::string RankLayout::RoleName(int rank) const {
    const unsigned r = roles[size_t(rank)];
    std::string s;
    // Appended piece by piece: g++ 12 warns falsely (-Wrestrict) on "literal" + std::string&&.
    auto add = [&](const char* name) {
        if (!s.empty()) s += '+';
        s += name;
    };
    if (r & kRoleHost) add("host");
    if (r & kRolePu) add("PU");
    if (r & kRoleAu) add("AU");
    if (r & kRoleController) add("controller");
    return s;
}

std::string RankLayout::Describe() const {
    std::string s;
    for (int r = 0; r < size; ++r) {
        if (r) s += ", ";
        s += std::to_string(r);
        s += ' ';
        s += RoleName(r);
    }
    return s;
}

int RankLayout::PuSubcubeBits(int rank, int maxBits) const {
    int bits = 0;
    while (bits < maxBits) {
        const int next = bits + 1;
        const int base = rank & ~((1 << next) - 1);
        bool allPus = base + (1 << next) <= size;
        for (int r = base; allPus && r < base + (1 << next); ++r) allPus = (roles[size_t(r)] & kRolePu) != 0;
        if (!allPus) break;
        bits = next;
    }
    return bits;
}

std::string RankLayout::DescribeSenders(const std::vector<int>& senders, int receiver,
                                        Topology topology) const {
    std::string s;
    auto add = [&](int r) {
        s += std::to_string(r);
        s += " (";
        s += RoleName(r);
        s += ')';
    };
    for (int r : senders) {
        if (!s.empty()) s += ", ";
        add(r);
        if (topology != Topology::kHypercube) continue;
        const std::vector<int> via = EcubeVia(r, receiver);
        for (size_t i = 0; i < via.size(); ++i) {
            s += i == 0 ? " via " : " then ";
            add(via[i]);
        }
    }
    return s;
}

}  // namespace setmpi
