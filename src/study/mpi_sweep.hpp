#pragma once
// `mpirun -n R deltasim sweep ...`: rank 0 hands the study's points out one at a time to ranks
// 1..R-1 (a slow run holds up no one else's share) and writes the study file; the other ranks
// run points. Built when CMake finds MPI (DELTASIM_WITH_MPI); without it, or outside mpirun,
// a study runs in threads.
#include "deltasim/study/sweep.hpp"

namespace deltasim::cli {

/// The number of ranks mpirun started (1 outside mpirun or without MPI); initialises MPI when > 1.
int mpi_ranks();
int mpi_rank();
void mpi_finish();
/// Ends every rank with `code` (rank 0 failed before or while handing out the points).
[[noreturn]] void mpi_abort(int code);

/// Rank 0's distributor: every point to a worker rank, results back.
PointDistributor mpi_distributor();
/// A worker rank: runs the points rank 0 sends until it says stop.
void mpi_work(const StudyDefinition& study);

}  // namespace deltasim::cli
