// Runs beyond one machine: a thin layer over MPI (OpenMPI) so that the rest of the code sees
// ranks, barriers and nothing else. Without MPI support, or when not started by mpirun, there
// is one rank.
#pragma once

namespace headstart {

/// Starts MPI when the process was launched by mpirun (idempotent); call once from main.
void initParallel(int* argc, char*** argv);
/// Ends MPI if it was started.
void finalizeParallel();

int parallelRank();  ///< this process's rank, 0 when alone
int parallelSize();  ///< number of ranks, 1 when alone
/// Waits for every rank (no-op when alone).
void parallelBarrier();
/// True when this build has MPI support.
bool parallelAvailable();

}  // namespace headstart
