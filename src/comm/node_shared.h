// Bytes that the ranks of one machine read from a single copy: an MPI-3 shared-memory window
// per machine (MPI_COMM_TYPE_SHARED), filled once. The cached scheme keeps SET's bricks so:
// eight ranks on a laptop hold one copy, as eight threads would, instead of eight (less
// memory, and the copies do not crowd each other out of the shared cache). Where the MPI
// library cannot make a shared window, every rank gets a private copy instead.
#pragma once

#include <mpi.h>

#include <cstddef>
#include <vector>

namespace setmpi {

class NodeSharedBytes {
public:
    struct Part {
        const void* data;  // null except on the source rank
        size_t size;       // the same on every rank
    };
    // Collective over all ranks. Rank `source` passes the parts' bytes (the others pass null
    // pointers and the same sizes); on return every rank reads part i at Data(i) until Free.
    // One window for all the parts: each window costs every rank a round of collectives.
    NodeSharedBytes(const std::vector<Part>& parts, int source);
    NodeSharedBytes(const void* data, size_t size, int source)
        : NodeSharedBytes(std::vector<Part>{{data, size}}, source) {}
    ~NodeSharedBytes();  // not collective: call Free first on the way out of a run
    NodeSharedBytes(const NodeSharedBytes&) = delete;
    NodeSharedBytes& operator=(const NodeSharedBytes&) = delete;

    const char* Data(size_t part = 0) const { return data_ + offsets_[part]; }  // 64-byte aligned
    size_t Size(size_t part = 0) const { return sizes_[part]; }
    // Whether the bytes are shared with the machine's other ranks (false: a private copy).
    bool Shared() const { return win_ != MPI_WIN_NULL; }
    // Collective over the ranks of the machine: releases the window. Nothing may read Data()
    // after it.
    void Free();

private:
    const char* data_ = nullptr;
    std::vector<size_t> offsets_, sizes_;  // per part, in the window
    MPI_Comm node_ = MPI_COMM_NULL;
    MPI_Win win_ = MPI_WIN_NULL;
    std::vector<char> private_;  // when no shared window could be made
};

}  // namespace setmpi
