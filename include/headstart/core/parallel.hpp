// Runs beyond one machine: a thin layer over MPI (OpenMPI) so that the rest of the code sees
// ranks, barriers and nothing else. Without MPI support, or when not started by mpirun, there
// is one rank.
#pragma once

#include <string>

namespace headstart {

/// Starts MPI when the process was launched by mpirun (idempotent); call once from main.
void initParallel(int* argc, char*** argv);
/// Ends MPI if it was started; after markParallelRankLost, without MPI_Finalize (Open MPI
/// 4.1's waits there for the dead rank, for ever).
void finalizeParallel();
/// Says that another rank was taken for dead (under `mpirun --enable-recovery`, where the job
/// outlives it).
void markParallelRankLost();
/// Whether markParallelRankLost was called.
bool parallelRankLost();

int parallelRank();  ///< this process's rank, 0 when alone
int parallelSize();  ///< number of ranks, 1 when alone
/// Waits for every rank (no-op when alone).
void parallelBarrier();
/// True when this build has MPI support.
bool parallelAvailable();

/// Sends bytes to a rank under a tag of the caller's (blocking until the buffer may be reused);
/// false without MPI or on an MPI error. With `timeoutSeconds` >= 0, false also when the send
/// has not completed by then (a rank that died takes no large message: its send would wait
/// for ever); such a send's copy of the bytes is kept until the process ends.
bool parallelSend(int to, int tag, const std::string& bytes, double timeoutSeconds = -1.0);
/// Whether a message from any rank waits to be received (does not block): its source and tag.
bool parallelProbe(int* source, int* tag);
/// Receives the next message from rank `of` (-1: any), whatever its tag, blocking until it
/// comes; says its source and tag. Throws std::runtime_error without MPI.
std::string parallelReceive(int of, int* source, int* tag);

}  // namespace headstart
