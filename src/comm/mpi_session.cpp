#include "comm/mpi_session.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <thread>

namespace setmpi {

bool LaunchedByMpi() {
    // Open MPI's mpirun, PMIx launchers (Open MPI 5, Slurm with --mpi=pmix) and PMI-1/2
    // launchers (MPICH's hydra, Slurm's srun). A Slurm step without PMI starts copies that
    // would each be a singleton anyway.
    for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"}) {
        if (std::getenv(name)) return true;
    }
    return false;
}

MpiSession::MpiSession(int& argc, char**& argv) {
    // A process started without a launcher is one rank: MPI's singleton start-up (it starts a
    // runtime daemon) would add about 0.3 s to every single-process run, --help included.
    if (!LaunchedByMpi()) return;
    initialised_ = true;
    // hwloc, inside MPI_Init, reads every PCI device's configuration space to place I/O
    // devices, a large part of a rank's start-up in a virtual machine (perf: the kernel's
    // pci_user_read_config_dword). Open MPI binds and picks transports from the CPU and memory
    // topology without it. A user's own HWLOC_COMPONENTS wins.
    setenv("HWLOC_COMPONENTS", "-pci,-linuxio", 0);
    int provided = 0;
    CheckMpi(MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
    // Errors come back as codes, so they can be reported with the call, rank and role.
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
    if (!initialised_) return;
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
}

std::string MpiSession::Prefix() const {
    return "[rank " + std::to_string(rank_) + " " + role_ + "]";
}

void MpiSession::Abort(const std::string& why, int code) const {
    std::fprintf(stderr, "%s fatal: %s\n", Prefix().c_str(), why.c_str());
    std::fflush(stderr);
    if (!initialised_) std::exit(code);
    MPI_Abort(MPI_COMM_WORLD, code);
    std::abort();
}

void CheckMpi(int rc, const char* call) {
    if (rc == MPI_SUCCESS) return;
    char text[MPI_MAX_ERROR_STRING];
    int len = 0;
    MPI_Error_string(rc, text, &len);
    throw std::runtime_error(std::string(call) + " failed: " + std::string(text, size_t(len)));
}

namespace {

// Waits for a non-blocking collective, sleeping between tests (50 us, growing to 1 ms): a
// blocking MPI_Bcast polls, and on an oversubscribed machine the ranks waiting for the root
// would take the cores from the root that is still building what they wait for. Only for the
// small first message of a collective (the sizes): Open MPI moves a non-blocking
// collective's data on only inside MPI calls, so a large one waited for this way would crawl
// (59 MB took 0.5 s); the data itself then goes by a blocking call, which starts at once.
void WaitSleeping(MPI_Request& request, const char* call) {
    int sleepUs = 50;
    for (;;) {
        int done = 0;
        CheckMpi(MPI_Test(&request, &done, MPI_STATUS_IGNORE), call);
        if (done) return;
        std::this_thread::sleep_for(std::chrono::microseconds(sleepUs));
        sleepUs = std::min(1000, 2 * sleepUs);
    }
}

}  // namespace

std::vector<std::vector<char>> GatherBytes(const std::vector<char>& mine, int root) {
    int rank = 0, size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    int n = int(mine.size());
    std::vector<int> counts(size_t(size), 0), displs(size_t(size), 0);
    MPI_Request request;
    CheckMpi(MPI_Igather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, root, MPI_COMM_WORLD,
                         &request),
             "MPI_Igather");
    WaitSleeping(request, "MPI_Igather");
    std::vector<char> all;
    if (rank == root) {
        int total = 0;
        for (int r = 0; r < size; ++r) {
            displs[size_t(r)] = total;
            total += counts[size_t(r)];
        }
        all.resize(size_t(total));
    }
    CheckMpi(MPI_Gatherv(mine.data(), n, MPI_CHAR, all.data(), counts.data(), displs.data(),
                         MPI_CHAR, root, MPI_COMM_WORLD),
             "MPI_Gatherv");
    std::vector<std::vector<char>> out;
    if (rank == root) {
        for (int r = 0; r < size; ++r) {
            out.emplace_back(all.begin() + displs[size_t(r)],
                             all.begin() + displs[size_t(r)] + counts[size_t(r)]);
        }
    }
    return out;
}


void BroadcastBytes(std::vector<char>& bytes, int root) {
    unsigned long long n = bytes.size();
    MPI_Request request;
    CheckMpi(MPI_Ibcast(&n, 1, MPI_UNSIGNED_LONG_LONG, root, MPI_COMM_WORLD, &request),
             "MPI_Ibcast");
    WaitSleeping(request, "MPI_Ibcast");
    bytes.resize(size_t(n));
    // In pieces below 2 GiB: MPI counts are ints.
    constexpr size_t kPiece = size_t(1) << 30;
    for (size_t at = 0; at < bytes.size(); at += kPiece) {
        const int len = int(std::min(kPiece, bytes.size() - at));
        CheckMpi(MPI_Bcast(bytes.data() + at, len, MPI_BYTE, root, MPI_COMM_WORLD), "MPI_Bcast");
    }
}

std::vector<char> ScatterBytes(const std::vector<std::vector<char>>& parts, int root) {
    int rank = 0, size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    std::vector<int> counts(size_t(size), 0), displs(size_t(size), 0);
    std::vector<char> all;
    if (rank == root) {
        int total = 0;
        for (int r = 0; r < size; ++r) {
            counts[size_t(r)] = int(parts[size_t(r)].size());
            displs[size_t(r)] = total;
            total += counts[size_t(r)];
            all.insert(all.end(), parts[size_t(r)].begin(), parts[size_t(r)].end());
        }
    }
    int n = 0;
    CheckMpi(MPI_Scatter(counts.data(), 1, MPI_INT, &n, 1, MPI_INT, root, MPI_COMM_WORLD),
             "MPI_Scatter");
    std::vector<char> mine(static_cast<size_t>(n), 0);
    CheckMpi(MPI_Scatterv(all.data(), counts.data(), displs.data(), MPI_BYTE, mine.data(), n,
                          MPI_BYTE, root, MPI_COMM_WORLD),
             "MPI_Scatterv");
    return mine;
}

void BarrierPolling(const std::function<void()>& poll) {
    MPI_Request request;
    CheckMpi(MPI_Ibarrier(MPI_COMM_WORLD, &request), "MPI_Ibarrier");
    for (;;) {
        int done = 0;
        CheckMpi(MPI_Test(&request, &done, MPI_STATUS_IGNORE), "MPI_Test");
        if (done) return;
        poll();
        std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
}

void BarrierSleeping() {
    MPI_Request request;
    CheckMpi(MPI_Ibarrier(MPI_COMM_WORLD, &request), "MPI_Ibarrier");
    WaitSleeping(request, "MPI_Ibarrier");
}

}  // namespace setmpi
