#include "mpi_sweep.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "deltasim/study/design.hpp"

namespace deltasim::cli {
namespace {

bool launched_by_mpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* s = std::getenv(v); s && std::atoi(s) > 1) return true;
  return false;
}

/// The MPI plugin's entry points (mpi_plugin.cpp), loaded on first use.
struct Plugin {
  int (*init)() = nullptr;
  int (*rank)() = nullptr;
  void (*finish)() = nullptr;
  void (*abort)(int) = nullptr;
  void (*distribute)(const long*, long, int, void (*)(void*, const double*, const char*, int), void*) = nullptr;
  void (*work)(int, void (*)(void*, long, double*, std::string*), void*) = nullptr;
  bool loaded = false, initialised = false;
};

Plugin& plugin() {
  static Plugin p;
  if (p.loaded) return p;
  p.loaded = true;
  // Beside the executable (the build tree), or in the installed lib/deltasim.
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  void* handle = nullptr;
  for (const auto& dir : {exe.parent_path(), exe.parent_path().parent_path() / "lib" / "deltasim"}) {
    // RTLD_GLOBAL: OpenMPI's own components look its symbols up globally.
    handle = dlopen((dir / "libdeltasim_mpi.so").c_str(), RTLD_NOW | RTLD_GLOBAL);
    if (handle) break;
  }
  if (!handle)
    throw StudyError(
        "started by mpirun, but this deltasim was built without MPI (libdeltasim_mpi.so not found beside it; "
        "install libopenmpi-dev and rebuild)");
  auto load = [&](auto& fn, const char* name) {
    fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(handle, name));
  };
  load(p.init, "deltasim_mpi_init");
  load(p.rank, "deltasim_mpi_rank");
  load(p.finish, "deltasim_mpi_finish");
  load(p.abort, "deltasim_mpi_abort");
  load(p.distribute, "deltasim_mpi_distribute");
  load(p.work, "deltasim_mpi_work");
  if (!p.init || !p.rank || !p.finish || !p.abort || !p.distribute || !p.work)
    throw StudyError("libdeltasim_mpi.so is incomplete");
  return p;
}

/// RunMetrics as numbers (the message goes separately): the point's index first.
int packed_size() { return static_cast<int>(1 + packed_metrics_size()); }

void pack(long index, const RunMetrics& m, double* v) {
  v[0] = static_cast<double>(index);
  pack_metrics(m, v + 1);
}

RunMetrics unpack(const double* v, long& index) {
  index = static_cast<long>(v[0]);
  return unpack_metrics(v + 1);
}

}  // namespace

int mpi_ranks() {
  if (!launched_by_mpirun()) return 1;
  Plugin& p = plugin();
  p.initialised = true;
  return p.init();
}

int mpi_rank() { return plugin().initialised ? plugin().rank() : 0; }

void mpi_finish() {
  if (launched_by_mpirun() && plugin().initialised) plugin().finish();
}

void mpi_abort(int code) {
  plugin().abort(code);
  std::exit(code);  // MPI_Abort does not return; this keeps the promise if it did
}

PointDistributor mpi_distributor() {
  return [](const std::vector<std::size_t>& todo, const std::function<void(std::size_t, RunMetrics)>& done) {
    const std::vector<long> indices(todo.begin(), todo.end());
    struct Context {
      const std::function<void(std::size_t, RunMetrics)>* done;
    } context{&done};
    plugin().distribute(
        indices.data(), static_cast<long>(indices.size()), packed_size(),
        [](void* c, const double* packed, const char* message, int length) {
          long index = 0;
          RunMetrics m = unpack(packed, index);
          // The texts: the message, then after a NUL the verdict's limiting (mpi_work).
          const std::string texts(message, static_cast<std::size_t>(length));
          const std::size_t split = texts.find('\0');
          m.message = texts.substr(0, split);
          if (split != std::string::npos) m.limiting = texts.substr(split + 1);
          (*static_cast<Context*>(c)->done)(static_cast<std::size_t>(index), std::move(m));
        },
        &context);
  };
}

void mpi_work(const StudyDefinition& study) {
  struct Context {
    const StudyDefinition* study;
    std::vector<StudyPoint> points;
    SolverWorkspace workspace;  // this rank's solver memory, from one point to the next
  } context{nullptr, expand_study(study), {}};
  const StudyDefinition prepared = with_base_case_text(study);  // read once, as rank 0 does
  context.study = &prepared;
  plugin().work(
      packed_size(),
      [](void* c, long index, double* packed, std::string* message) {
        auto& ctx = *static_cast<Context*>(c);
        RunMetrics m;
        if (index >= 0 && static_cast<std::size_t>(index) < ctx.points.size())
          m = run_study_point(*ctx.study, ctx.points[static_cast<std::size_t>(index)], &ctx.workspace);
        else
          m.status = 2, m.message = fmt::format("no point {} in this study", index);
        pack(index, m, packed);
        *message = m.message;
        message->push_back('\0');
        *message += m.limiting;
      },
      &context);
}

}  // namespace deltasim::cli
