#include "headstart/core/parallel.hpp"

#include <cstdlib>

#ifdef HEADSTART_WITH_MPI
#include <mpi.h>
#endif

namespace headstart {

namespace {
bool started = false;
int rank = 0, size = 1;
}  // namespace

void initParallel(int* argc, char*** argv) {
#ifdef HEADSTART_WITH_MPI
  // Only under a launcher: a plain run stays a plain process (no MPI start-up cost).
  const bool launched =
      std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
  int already = 0;
  MPI_Initialized(&already);
  if (!launched || already || started) return;
  MPI_Init(argc, argv);
  started = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
#else
  (void)argc;
  (void)argv;
#endif
}

void finalizeParallel() {
#ifdef HEADSTART_WITH_MPI
  if (started) MPI_Finalize();
  started = false;
#endif
}

int parallelRank() {
  return rank;
}
int parallelSize() {
  return size;
}

void parallelBarrier() {
#ifdef HEADSTART_WITH_MPI
  if (started) MPI_Barrier(MPI_COMM_WORLD);
#endif
}

bool parallelAvailable() {
#ifdef HEADSTART_WITH_MPI
  return true;
#else
  return false;
#endif
}

}  // namespace headstart
