// libdeltasim_mpi: MPI transport for `mpirun -n R deltasim sweep`, loaded by the executable only
// under mpirun (dlopen), so that no other command pays for MPI's libraries at start-up. It moves
// point indices and packed results; what a point is, the executable knows (mpi_sweep.cpp).
#include <mpi.h>

#include <string>
#include <vector>

namespace {
constexpr int kWork = 1, kResult = 2, kMessage = 3;
constexpr long kStop = -1;
}  // namespace

extern "C" {

int deltasim_mpi_init() {
  int initialised = 0, size = 1;
  MPI_Initialized(&initialised);
  if (!initialised) MPI_Init(nullptr, nullptr);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return size;
}

int deltasim_mpi_rank() {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  return rank;
}

/// Rank 0 cannot go on (a bad study, an output it cannot write): end every rank, which would
/// otherwise wait for work forever.
void deltasim_mpi_abort(int code) { MPI_Abort(MPI_COMM_WORLD, code); }

void deltasim_mpi_finish() {
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (!finalised) MPI_Finalize();
}

/// Rank 0: each index in `todo` to a worker, one at a time to whoever is free; `done` gets each
/// result (`packed` of `width` numbers and the message).
void deltasim_mpi_distribute(const long* todo, long n, int width,
                             void (*done)(void* context, const double* packed, const char* message, int length),
                             void* context) {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  long next = 0, outstanding = 0;
  for (int w = 1; w < size; ++w) {
    const long k = next < n ? todo[next++] : kStop;
    MPI_Send(&k, 1, MPI_LONG, w, kWork, MPI_COMM_WORLD);
    if (k != kStop) ++outstanding;
  }
  std::vector<double> buffer(static_cast<std::size_t>(width));
  while (outstanding > 0) {
    MPI_Status status;
    MPI_Recv(buffer.data(), width, MPI_DOUBLE, MPI_ANY_SOURCE, kResult, MPI_COMM_WORLD, &status);
    const int from = status.MPI_SOURCE;
    MPI_Probe(from, kMessage, MPI_COMM_WORLD, &status);
    int length = 0;
    MPI_Get_count(&status, MPI_CHAR, &length);
    std::string message(static_cast<std::size_t>(length), '\0');
    MPI_Recv(message.data(), length, MPI_CHAR, from, kMessage, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    --outstanding;
    const long k = next < n ? todo[next++] : kStop;
    MPI_Send(&k, 1, MPI_LONG, from, kWork, MPI_COMM_WORLD);
    if (k != kStop) ++outstanding;
    done(context, buffer.data(), message.data(), length);
  }
}

/// A worker rank: `run` fills `packed` (width numbers) and the message for each index rank 0
/// sends, until it sends stop.
void deltasim_mpi_work(int width, void (*run)(void* context, long index, double* packed, std::string* message),
                       void* context) {
  std::vector<double> packed(static_cast<std::size_t>(width));
  for (;;) {
    long k = kStop;
    MPI_Recv(&k, 1, MPI_LONG, 0, kWork, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (k == kStop) return;
    std::string message;
    run(context, k, packed.data(), &message);
    MPI_Send(packed.data(), width, MPI_DOUBLE, 0, kResult, MPI_COMM_WORLD);
    MPI_Send(message.data(), static_cast<int>(message.size()), MPI_CHAR, 0, kMessage, MPI_COMM_WORLD);
  }
}

}  // extern "C"
