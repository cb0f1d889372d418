// The only code that calls MPI: initialisation and finalisation as RAII, the rank's identity,
// error checking that names the call, the MPI error string, the rank and its role.
#pragma once

#include <mpi.h>

#include <functional>
#include <string>
#include <vector>

namespace setmpi {

// Whether a launcher (mpirun, srun, hydra) started this process, read from the environment
// it sets. Such a launcher also hides the terminal from the ranks (it forwards their stderr).
bool LaunchedByMpi();

class MpiSession {
public:
    // Initialises MPI when a launcher started the process; otherwise the process is rank 0
    // of 1 and MPI is never called.
    MpiSession(int& argc, char**& argv);
    ~MpiSession();
    MpiSession(const MpiSession&) = delete;
    MpiSession& operator=(const MpiSession&) = delete;

    int Rank() const { return rank_; }
    int Size() const { return size_; }
    const std::string& Role() const { return role_; }
    void SetRole(std::string role) { role_ = std::move(role); }
    // "[rank 3 AU]"
    std::string Prefix() const;
    // Ends the whole job after printing why; never returns.
    [[noreturn]] void Abort(const std::string& why, int code) const;

private:
    bool initialised_ = false;
    int rank_ = 0;
    int size_ = 1;
    std::string role_ = "host";
};

// Throws std::runtime_error naming the call and MPI_Error_string when rc != MPI_SUCCESS.
void CheckMpi(int rc, const char* call);

// Gathers variable-sized byte blocks to rank 0 (set-up and final reductions only).
std::vector<std::vector<char>> GatherBytes(const std::vector<char>& mine, int root);
// The root's bytes on every rank (set-up).
void BroadcastBytes(std::vector<char>& bytes, int root);
// Block r of the root's `parts` (one per rank) on rank r (set-up).
std::vector<char> ScatterBytes(const std::vector<std::vector<char>>& parts, int root);
// A barrier that keeps calling poll() while it waits (the end of a run, when ranks still
// forward each other's last messages), sleeping a little between polls.
void BarrierPolling(const std::function<void()>& poll);
// A barrier whose waiting ranks sleep (the end of a run: the host writes the image while the
// others wait, and a polling wait would take a core from its compression threads).
void BarrierSleeping();

}  // namespace setmpi
