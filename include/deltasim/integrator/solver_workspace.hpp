#pragma once
// Solver memory that a caller keeps from one run to the next: a study's worker thread, a Monte
// Carlo loop, a Python object. A run given a workspace starts on the IDA memory (SUNDIALS
// context, vectors, matrix, KLU) that the last run on it left, when that run had the same size,
// linear solver and sparsity pattern, and leaves its own there when it ends. IDAReInit and the
// options set again give it the numbers of a fresh IDA, to the bit
// (tests/integrator/test_ida_integrator.cpp). A run without one starts fresh and frees its memory.
// One workspace serves one run at a time: give each thread its own.
#include <memory>

namespace deltasim {

struct IdaResources;

class SolverWorkspace {
 public:
  SolverWorkspace();
  ~SolverWorkspace();
  SolverWorkspace(SolverWorkspace&&) noexcept;
  SolverWorkspace& operator=(SolverWorkspace&&) noexcept;
  SolverWorkspace(const SolverWorkspace&) = delete;
  SolverWorkspace& operator=(const SolverWorkspace&) = delete;

  /// How many runs have started on memory an earlier run left here.
  long reuses() const { return reuses_; }
  /// Frees what it holds: the next run on it starts fresh.
  void release();

  // The integrators' side: the memory a run takes when it starts and gives back when it ends.
  std::unique_ptr<IdaResources> take_ida();
  const IdaResources* ida() const { return ida_.get(); }
  void keep_ida(std::unique_ptr<IdaResources> resources);
  void count_reuse() { ++reuses_; }

 private:
  std::unique_ptr<IdaResources> ida_;
  long reuses_ = 0;
};

}  // namespace deltasim
