#pragma once
// Solver memory that a caller keeps from one run to the next: a study's worker thread, a Monte
// Carlo loop, a Python object. A run given a workspace starts on the IDA memory (SUNDIALS
// context, vectors, matrix, KLU) that the last run on it left, when that run had the same size,
// linear solver and sparsity pattern, and leaves its own there when it ends. IDAReInit and the
// options set again give it the numbers of a fresh IDA, to the bit
// (tests/simulation/test_run_result.cpp). A run without one starts fresh and frees its memory.
// One workspace serves one run at a time (a second run on it at once is refused with
// std::logic_error): give each thread its own. It stays where it was made (no moves), and must
// outlive every run given it.
#include <atomic>
#include <memory>

namespace deltasim {

struct IdaResources;

class SolverWorkspace {
 public:
  SolverWorkspace();
  ~SolverWorkspace();
  SolverWorkspace(const SolverWorkspace&) = delete;
  SolverWorkspace& operator=(const SolverWorkspace&) = delete;

  /// How many runs have started on memory an earlier run left here.
  long reuses() const { return reuses_.load(); }
  /// Frees what it holds: the next run on it starts fresh. Throws std::logic_error during a run.
  void release();

  // The integrators' side. A run claims the workspace when it starts (std::logic_error if another
  // run holds it), takes the memory if it fits, and gives its own back when it ends.
  void claim();
  const IdaResources* ida() const { return ida_.get(); }
  std::unique_ptr<IdaResources> take_ida();
  void count_reuse() { ++reuses_; }
  /// Keeps the ending run's memory and frees the workspace for the next run; without memory (a
  /// run that made none whole), keeps what it held.
  void give_back(std::unique_ptr<IdaResources> resources);
  void give_back();

 private:
  std::unique_ptr<IdaResources> ida_;
  std::atomic<long> reuses_{0};
  std::atomic<bool> in_use_{false};
};

}  // namespace deltasim
