// The Transport of a real run: MPI point-to-point messages on MPI_COMM_WORLD, non-blocking
// both ways (MPI_Isend, MPI_Iprobe + MPI_Recv), so a rank never sits in a blocking call that
// Open MPI would spend polling: waiting is the caller's back-off (src/app).
#pragma once

#include <mpi.h>

#include <list>
#include <vector>

#include "dist/transport.h"

namespace setmpi {

class MpiTransport : public Transport {
public:
    MpiTransport();
    ~MpiTransport() override;
    int Rank() const override { return rank_; }
    int Size() const override { return size_; }
    void Send(int to, std::vector<char> bytes) override;
    bool Receive(std::vector<char>& bytes) override;
    bool SendsPending() override;

private:
    struct Pending {
        std::vector<char> bytes;
        MPI_Request request;
    };
    void Reap();

    int rank_ = 0, size_ = 1;
    std::list<Pending> pending_;
};

constexpr int kRayTrafficTag = 7;

}  // namespace setmpi
