// Worker processes on one machine: the commands that run many independent solves (bench,
// expert) fork them, because CBC's driver keeps global state and is not safe in threads.
#pragma once

#include <functional>

namespace headstart {

/// Runs work(0) .. work(jobs - 1): inline when jobs is 1, else each in a forked process,
/// calling poll() (if set) about every half second while they run. A worker that throws
/// prints its message and fails; throws std::runtime_error naming `what` when any worker
/// failed.
void runWorkerProcesses(int jobs, const std::function<void(int)>& work,
                        const std::function<void()>& poll, const char* what);

}  // namespace headstart
