#pragma once

namespace setmpi {

// The cores this thread may run on.
int AvailableCores();

// Lets this thread (and the threads it starts from now on) run on every core of the machine,
// and returns how many that is. mpirun binds a rank to one core when the ranks do not
// outnumber the cores; the host's output, written after every rank has stopped tracing,
// would otherwise compress on that one core with all its threads.
int WidenToAllCores();

}  // namespace setmpi
