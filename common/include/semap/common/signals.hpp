#pragma once
// SIGTERM, SIGINT and SIGHUP end a stage or the runner without leaving temporaries behind:
// a thread of its own waits for them, passes them on to the child processes still running (so
// they clean up too), removes this process's temporaries and then ends the process by the same
// signal, so whoever sent it sees it as the cause. SIGKILL cannot be caught: the temporaries it
// leaves are removed by the next write to the same target and by the runner's sweep of its
// run folder (atomic_file.hpp).
namespace semap {

// Call first in main, before any thread starts: the signals are blocked in every thread but the
// one that waits for them. Children get an unblocked mask (subprocess.cpp). Safe to call twice.
void clean_up_on_termination_signals();

}  // namespace semap
