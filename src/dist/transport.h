// Byte messages between ranks: what a Router needs from MPI (src/comm/mpi_transport.h) or,
// in unit tests, from queues in one process. Sends never block; the transport keeps the
// buffer until it has gone.
#pragma once

#include <vector>

namespace setmpi {

class Transport {
public:
    virtual ~Transport() = default;
    virtual int Rank() const = 0;
    virtual int Size() const = 0;
    virtual void Send(int to, std::vector<char> bytes) = 0;
    // The next message that arrived for this rank, if any.
    virtual bool Receive(std::vector<char>& bytes) = 0;
    // Whether some send has not completed yet.
    virtual bool SendsPending() = 0;
};

}  // namespace setmpi
