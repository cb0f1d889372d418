#include "mpi_session.h"

#include <cstdio>
#include <stdexcept>

namespace setmpi {

MpiSession::MpiSession(int& argc, char**& argv) {
    int provided = 0;
    CheckMpi(MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
    // Errors come back as codes, so they can be reported with the call, rank and role.
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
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

std::vector<std::vector<char>> GatherBytes(const std::vector<char>& mine, int root) {
    int rank = 0, size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    int n = int(mine.size());
    std::vector<int> counts(size_t(size), 0), displs(size_t(size), 0);
    CheckMpi(MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, root, MPI_COMM_WORLD),
             "MPI_Gather");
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

}  // namespace setmpi
