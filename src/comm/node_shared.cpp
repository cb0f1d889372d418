#include "comm/node_shared.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

#include "comm/mpi_session.h"

namespace setmpi {
namespace {

// MPI counts are ints: large transfers go in pieces below 2 GiB.
constexpr size_t kPiece = size_t(1) << 30;

void BroadcastInPieces(char* data, size_t size, int root, MPI_Comm comm) {
    for (size_t at = 0; at < size; at += kPiece) {
        const int len = int(std::min(kPiece, size - at));
        CheckMpi(MPI_Bcast(data + at, len, MPI_BYTE, root, comm), "MPI_Bcast");
    }
}

}  // namespace

NodeSharedBytes::NodeSharedBytes(const std::vector<Part>& parts, int source) {
    // The parts one after another, each on a cache line: the walks load blocks aligned.
    constexpr size_t kAlign = 64;
    size_t size = 0;
    for (const Part& part : parts) {
        offsets_.push_back(size);
        sizes_.push_back(part.size);
        size += (part.size + kAlign - 1) / kAlign * kAlign;
    }
    auto fill = [&](char* to) {
        for (size_t i = 0; i < parts.size(); ++i) {
            if (parts[i].size > 0) std::memcpy(to + offsets_[i], parts[i].data, parts[i].size);
        }
    };
    int world = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &world);
    CheckMpi(MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, world, MPI_INFO_NULL,
                                 &node_),
             "MPI_Comm_split_type");
    int nodeRank = 0;
    MPI_Comm_rank(node_, &nodeRank);
    // Try the shared window; a library or machine without one reports an error here rather
    // than aborting, and every rank then takes the private way (the outcome is agreed on).
    MPI_Comm_set_errhandler(node_, MPI_ERRORS_RETURN);
    char* base = nullptr;
    // kAlign bytes more, to start the data on a cache line: the window's base need not be
    // (its offset in the page is the same in every process).
    const int rc = MPI_Win_allocate_shared(MPI_Aint(nodeRank == 0 ? size + kAlign : 0),
                                           1, MPI_INFO_NULL, node_, &base, &win_);
    int ok = rc == MPI_SUCCESS ? 1 : 0, allOk = 0;
    CheckMpi(MPI_Allreduce(&ok, &allOk, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD), "MPI_Allreduce");
    if (!allOk) {
        if (rc == MPI_SUCCESS) MPI_Win_free(&win_);
        win_ = MPI_WIN_NULL;
        private_.resize(size + kAlign);
        char* at = private_.data();
        at += (kAlign - reinterpret_cast<uintptr_t>(at) % kAlign) % kAlign;
        if (world == source) fill(at);
        BroadcastInPieces(at, size, source, MPI_COMM_WORLD);
        data_ = at;
        return;
    }
    MPI_Aint got = 0;
    int unit = 1;
    char* shared = nullptr;
    CheckMpi(MPI_Win_shared_query(win_, 0, &got, &unit, &shared), "MPI_Win_shared_query");
    shared += (kAlign - reinterpret_cast<uintptr_t>(shared) % kAlign) % kAlign;
    CheckMpi(MPI_Win_fence(0, win_), "MPI_Win_fence");
    if (world == source) fill(shared);
    CheckMpi(MPI_Win_fence(0, win_), "MPI_Win_fence");
    // Other machines: the source's machine leader sends the bytes to the other leaders.
    int sourceHere = world == source ? 1 : 0, anyHere = 0;
    CheckMpi(MPI_Allreduce(&sourceHere, &anyHere, 1, MPI_INT, MPI_MAX, node_), "MPI_Allreduce");
    MPI_Comm leaders = MPI_COMM_NULL;
    CheckMpi(MPI_Comm_split(MPI_COMM_WORLD, nodeRank == 0 ? 0 : MPI_UNDEFINED, world, &leaders),
             "MPI_Comm_split");
    if (leaders != MPI_COMM_NULL) {
        int nLeaders = 1, me = 0;
        MPI_Comm_size(leaders, &nLeaders);
        MPI_Comm_rank(leaders, &me);
        if (nLeaders > 1) {
            std::vector<int> here(size_t(nLeaders), 0);
            CheckMpi(MPI_Allgather(&anyHere, 1, MPI_INT, here.data(), 1, MPI_INT, leaders),
                     "MPI_Allgather");
            const int root = int(std::find(here.begin(), here.end(), 1) - here.begin());
            BroadcastInPieces(shared, size, root, leaders);
        }
        MPI_Comm_free(&leaders);
    }
    CheckMpi(MPI_Win_fence(0, win_), "MPI_Win_fence");
    data_ = shared;
}

void NodeSharedBytes::Free() {
    if (win_ != MPI_WIN_NULL) MPI_Win_free(&win_);
    win_ = MPI_WIN_NULL;
    if (node_ != MPI_COMM_NULL) MPI_Comm_free(&node_);
    node_ = MPI_COMM_NULL;
    private_ = {};
    data_ = nullptr;
}

// Not collective: a rank unwinding after an error must not wait for the others here (the
// job is being aborted; MPI releases the window).
NodeSharedBytes::~NodeSharedBytes() = default;

}  // namespace setmpi
