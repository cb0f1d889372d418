// `mpirun -np N set_mpi SCENE` with SET: the PARALLEL_SET emulation (issue 5). Set-up by
// collectives (the host's structure cut and sent out), then every rank runs its Node in a
// loop with a back-off, then the counts are reduced to the host, which checks them and writes
// the outputs.
#pragma once

#include <optional>

#include "comm/mpi_session.h"
#include "common/image/exr_io.h"
#include "app/options.h"
#include "common/render/render.h"
#include "common/report/run_report.h"
#include "common/scene/setup.h"

namespace setmpi {

// Returns the exit code; `report` arrives with the scene and load fields filled.
int RunDistributed(MpiSession& mpi, const Options& options, const PreparedScene& prepared,
                   const FrameSpec& frame, RunReport& report, double sinceStart,
                   const std::optional<ExrImage>& reference);

}  // namespace setmpi
