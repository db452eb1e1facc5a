// Worker processes on one machine: the commands that run many independent solves (bench,
// expert) fork them, because CBC's driver keeps global state and is not safe in threads.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace headstart {

/// Runs work(0) .. work(jobs - 1): inline when jobs is 1, else each in a forked process,
/// calling poll() (if set) about every half second while they run. A worker that throws
/// prints its message and fails; throws std::runtime_error naming `what` when any worker
/// failed.
void runWorkerProcesses(int jobs, const std::function<void(int)>& work,
                        const std::function<void()>& poll, const char* what);

/// work(0) .. work(count - 1), each a value as bytes, shared out in contiguous blocks over
/// `jobs` forked processes (inline when jobs is 1 or count is small); the results in index
/// order. A block whose process dies or fails is done here instead, so the results are
/// always those of the sequential loop.
std::vector<std::string> mapInWorkerProcesses(int count, int jobs,
                                              const std::function<std::string(int)>& work);

}  // namespace headstart
