#include "mpi_sweep.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>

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
    throw StudyError("started by mpirun, but this deltasim was built without MPI (libdeltasim_mpi.so not found beside it; "
                     "install libopenmpi-dev and rebuild)");
  auto load = [&](auto& fn, const char* name) { fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(handle, name)); };
  load(p.init, "deltasim_mpi_init");
  load(p.rank, "deltasim_mpi_rank");
  load(p.finish, "deltasim_mpi_finish");
  load(p.abort, "deltasim_mpi_abort");
  load(p.distribute, "deltasim_mpi_distribute");
  load(p.work, "deltasim_mpi_work");
  if (!p.init || !p.rank || !p.finish || !p.abort || !p.distribute || !p.work) throw StudyError("libdeltasim_mpi.so is incomplete");
  return p;
}

/// RunMetrics as numbers (the message goes separately): the point's index first.
constexpr int kPacked = 13 + 15 + 5;

void pack(long index, const RunMetrics& m, double* v) {
  const double head[13] = {static_cast<double>(index), static_cast<double>(m.status), m.t_end, static_cast<double>(m.steps),
                           m.wall_s, m.max_constraint, m.max_energy_error, m.tracking ? 1.0 : 0.0, m.max_tracking_error,
                           m.rms_tracking_error, m.drive ? 1.0 : 0.0, m.electrical_energy,
                           static_cast<double>(m.limit_events)};
  std::copy(head, head + 13, v);
  std::size_t k = 13;
  for (const Vec3* x : {&m.max_abs_tau, &m.rms_tau, &m.max_abs_current, &m.rms_current, &m.max_abs_voltage}) {
    std::copy(x->data(), x->data() + 3, v + k);
    k += 3;
  }
  for (double x : {m.torque_margin, m.speed_margin, m.current_margin, m.rms_current_margin, m.voltage_margin}) v[k++] = x;
}

RunMetrics unpack(const double* v, long& index) {
  RunMetrics m;
  index = static_cast<long>(v[0]);
  m.status = static_cast<int>(v[1]);
  m.t_end = v[2];
  m.steps = static_cast<long>(v[3]);
  m.wall_s = v[4];
  m.max_constraint = v[5];
  m.max_energy_error = v[6];
  m.tracking = v[7] != 0;
  m.max_tracking_error = v[8];
  m.rms_tracking_error = v[9];
  m.drive = v[10] != 0;
  m.electrical_energy = v[11];
  m.limit_events = static_cast<long>(v[12]);
  std::size_t k = 13;
  for (Vec3* x : {&m.max_abs_tau, &m.rms_tau, &m.max_abs_current, &m.rms_current, &m.max_abs_voltage}) {
    *x = Vec3(v[k], v[k + 1], v[k + 2]);
    k += 3;
  }
  for (double* x : {&m.torque_margin, &m.speed_margin, &m.current_margin, &m.rms_current_margin, &m.voltage_margin}) *x = v[k++];
  return m;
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
        indices.data(), static_cast<long>(indices.size()), kPacked,
        [](void* c, const double* packed, const char* message, int length) {
          long index = 0;
          RunMetrics m = unpack(packed, index);
          m.message.assign(message, static_cast<std::size_t>(length));
          (*static_cast<Context*>(c)->done)(static_cast<std::size_t>(index), std::move(m));
        },
        &context);
  };
}

void mpi_work(const StudyDefinition& study) {
  struct Context {
    const StudyDefinition* study;
    std::vector<StudyPoint> points;
  } context{nullptr, expand_study(study)};
  const StudyDefinition prepared = with_base_case_text(study);  // read once, as rank 0 does
  context.study = &prepared;
  plugin().work(
      kPacked,
      [](void* c, long index, double* packed, std::string* message) {
        auto& ctx = *static_cast<Context*>(c);
        RunMetrics m;
        if (index >= 0 && static_cast<std::size_t>(index) < ctx.points.size())
          m = run_study_point(*ctx.study, ctx.points[static_cast<std::size_t>(index)]);
        else
          m.status = 2, m.message = fmt::format("no point {} in this study", index);
        pack(index, m, packed);
        *message = m.message;
      },
      &context);
}

}  // namespace deltasim::cli
