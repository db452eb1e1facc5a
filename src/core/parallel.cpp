#include "headstart/core/parallel.hpp"

#include <chrono>
#include <cstdlib>
#include <limits>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

#ifdef HEADSTART_WITH_MPI
#include <mpi.h>
#endif

namespace headstart {

namespace {
bool started = false;
bool rankLost = false;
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
  // Errors are the caller's to handle (a send to a rank that died, under
  // `mpirun --enable-recovery`), not a reason to end every rank.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
#else
  (void)argc;
  (void)argv;
#endif
}

void finalizeParallel() {
#ifdef HEADSTART_WITH_MPI
  if (started && !rankLost) MPI_Finalize();
  started = false;
#endif
}

void markParallelRankLost() {
  rankLost = true;
}
bool parallelRankLost() {
  return rankLost;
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

bool parallelSend(int to, int tag, const std::string& bytes, double timeoutSeconds) {
#ifdef HEADSTART_WITH_MPI
  if (!started || bytes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    return false;
  const int count = static_cast<int>(bytes.size());
  if (timeoutSeconds < 0)
    return MPI_Send(bytes.data(), count, MPI_BYTE, to, tag, MPI_COMM_WORLD) == MPI_SUCCESS;
  // A send that may be given up: its own copy of the bytes, which MPI may still read after
  // the request is let go (kept, then, until the process ends).
  static std::vector<std::unique_ptr<std::string>> abandoned;
  auto copy = std::make_unique<std::string>(bytes);
  MPI_Request request = MPI_REQUEST_NULL;
  if (MPI_Isend(copy->data(), count, MPI_BYTE, to, tag, MPI_COMM_WORLD, &request) != MPI_SUCCESS)
    return false;
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    int done = 0;
    if (MPI_Test(&request, &done, MPI_STATUS_IGNORE) != MPI_SUCCESS) {
      abandoned.push_back(std::move(copy));
      return false;
    }
    if (done) return true;
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >
        timeoutSeconds) {
      MPI_Request_free(&request);
      abandoned.push_back(std::move(copy));
      return false;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
#else
  (void)to;
  (void)tag;
  (void)bytes;
  (void)timeoutSeconds;
  return false;
#endif
}

bool parallelProbe(int* source, int* tag) {
#ifdef HEADSTART_WITH_MPI
  if (!started) return false;
  int flag = 0;
  MPI_Status st;
  if (MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st) != MPI_SUCCESS || !flag)
    return false;
  *source = st.MPI_SOURCE;
  *tag = st.MPI_TAG;
  return true;
#else
  (void)source;
  (void)tag;
  return false;
#endif
}

std::string parallelReceive(int of, int* source, int* tag) {
#ifdef HEADSTART_WITH_MPI
  if (!started) throw std::runtime_error("parallelReceive: MPI is not running");
  MPI_Status st;
  const int from = of < 0 ? MPI_ANY_SOURCE : of;
  if (MPI_Probe(from, MPI_ANY_TAG, MPI_COMM_WORLD, &st) != MPI_SUCCESS)
    throw std::runtime_error("parallelReceive: MPI_Probe failed");
  int count = 0;
  MPI_Get_count(&st, MPI_BYTE, &count);
  std::string bytes(static_cast<std::size_t>(count), '\0');
  if (MPI_Recv(bytes.data(), count, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE) != MPI_SUCCESS)
    throw std::runtime_error("parallelReceive: MPI_Recv failed");
  *source = st.MPI_SOURCE;
  *tag = st.MPI_TAG;
  return bytes;
#else
  (void)of;
  (void)source;
  (void)tag;
  throw std::runtime_error("parallelReceive: built without MPI");
#endif
}

}  // namespace headstart
