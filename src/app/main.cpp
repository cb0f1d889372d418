// set_mpi's entry point: MPI set-up, the command line, and the mapping of failures to exit
// codes (interface.md: 0 success, 1 run-time failure, 2 bad input or usage).
#include <csignal>
#include <cstdio>
#include <exception>
#include <new>
#include <unistd.h>

#include "app/run_job.h"
#include "common/util/atomic_file.h"
#include "comm/mpi_session.h"
#include "common/util/errors.h"
#include "common/util/interrupt.h"
#include "app/options.h"

namespace {

// First Ctrl-C: ask the loops to stop, so the run ends cleanly without outputs. Second: give
// up at once, removing any temporary file being written.
void OnInterrupt(int) {
    if (setmpi::InterruptFlag().exchange(true)) {
        setmpi::RemovePendingTempFiles();
        _exit(130);
    }
}

}  // namespace

int main(int argc, char** argv) {
    setmpi::MpiSession mpi(argc, argv);
    std::signal(SIGINT, OnInterrupt);
    std::signal(SIGTERM, OnInterrupt);
    const bool isHost = mpi.Rank() == 0;

    setmpi::Options options;
    try {
        switch (setmpi::ParseOptions(argc, argv, options)) {
            case setmpi::ParseOutcome::kHelp:
                if (isHost) std::fputs(setmpi::HelpText().c_str(), stdout);
                return 0;
            case setmpi::ParseOutcome::kVersion:
                if (isHost) std::fputs(setmpi::VersionText().c_str(), stdout);
                return 0;
            case setmpi::ParseOutcome::kRun:
                break;
        }
        return setmpi::RunJob(mpi, options);
    } catch (const setmpi::InputError& e) {
        // Every rank reads the same input and fails the same way: the host speaks for all.
        if (isHost) std::fprintf(stderr, "set_mpi: error: %s\n", e.what());
        return 2;
    } catch (const setmpi::UsageError& e) {
        if (isHost) std::fprintf(stderr, "set_mpi: error: %s\n", e.what());
        return 2;
    } catch (const setmpi::Interruption& e) {
        if (isHost) std::fprintf(stderr, "set_mpi: %s\n", e.what());
        return 130;
    } catch (const setmpi::RuntimeFailure& e) {
        if (mpi.Size() > 1) mpi.Abort(e.what(), 1);
        std::fprintf(stderr, "set_mpi: error: %s\n", e.what());
        return 1;
    } catch (const std::bad_alloc&) {
        if (mpi.Size() > 1) mpi.Abort("out of memory (see --max-memory)", 1);
        std::fprintf(stderr, "set_mpi: error: out of memory (see --max-memory)\n");
        return 1;
    } catch (const std::exception& e) {
        if (mpi.Size() > 1) mpi.Abort(e.what(), 1);
        std::fprintf(stderr, "%s fatal: %s\n", mpi.Prefix().c_str(), e.what());
        return 1;
    }
}
