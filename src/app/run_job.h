// One run of set_mpi: prepare the scene, guard the memory, build the structure, trace, and
// have the host write the outputs.
#pragma once

#include "comm/mpi_session.h"
#include "app/options.h"

namespace setmpi {

int RunJob(MpiSession& mpi, const Options& options);

}  // namespace setmpi
