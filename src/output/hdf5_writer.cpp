#include "deltasim/output/hdf5_writer.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <utility>
#include <variant>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>
#include <hdf5.h>

#include "deltasim/output/hdf5_handle.hpp"
#include "deltasim/output/replacing_file.hpp"
#include "deltasim/simulation/case.hpp"
#include "deltasim/simulation/run_record.hpp"
#include "deltasim/simulation/sample_layout.hpp"
#include "deltasim/version.hpp"
#include "hdf5_attributes.hpp"

namespace deltasim {

using namespace hdf5;

namespace {

constexpr hsize_t kMaxChunkRows = 1024;  // 48 KB for a 6-column dataset: inside HDF5's 1 MB chunk cache

/// An (N x cols) or (N) dataset that grows by appending buffered rows.
class Series {
 public:
  Series(hid_t parent, const char* name, const std::vector<std::string>& columns, const std::vector<std::string>& units,
         hid_t mem_type, bool one_dimensional, hsize_t chunk_rows, OutputCompression compression)
      : cols_(columns.size()),
        mem_type_(mem_type),
        rank_(one_dimensional ? 1 : 2),
        chunk_rows_(chunk_rows),
        row_bytes_(cols_ * (mem_type == H5T_NATIVE_DOUBLE ? sizeof(double) : sizeof(int))),
        filtered_(compression == OutputCompression::deflate) {
    const std::array<hsize_t, 2> dims{0, cols_}, max{H5S_UNLIMITED, cols_}, chunk{chunk_rows_, cols_};
    Handle space(checked(H5Screate_simple(rank_, dims.data(), max.data()), "H5Screate_simple"), H5Sclose);
    Handle plist(checked(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate"), H5Pclose);
    check(H5Pset_chunk(plist.get(), rank_, chunk.data()), "H5Pset_chunk");
    if (filtered_) {
      check(H5Pset_shuffle(plist.get()), "H5Pset_shuffle");
      check(H5Pset_deflate(plist.get(), 1), "H5Pset_deflate");
    }
    check(H5Pset_obj_track_times(plist.get(), false), "H5Pset_obj_track_times");
    const hid_t file_type = mem_type == H5T_NATIVE_DOUBLE ? H5T_IEEE_F64LE : H5T_STD_I32LE;
    dataset_ =
        Handle(checked(H5Dcreate2(parent, name, file_type, space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT), name),
               H5Dclose);
    set_attribute(dataset_.get(), "columns", columns);
    set_attribute(dataset_.get(), "units", units);
    buffer_.resize(chunk_rows_ * row_bytes_);
  }

  template <typename Row>
  void append(const Row& row) {
    append_raw(row.data());
  }

  /// One row into the chunk buffer (no allocation, no HDF5 call); a full chunk is written.
  template <typename T>
  void append_raw(const T* row) {
    std::memcpy(buffer_.data() + pending_ * row_bytes_, row, row_bytes_);
    if (++pending_ == chunk_rows_) flush();
  }

  hsize_t rows() const { return rows_; }
  unsigned long long chunk_bytes() const { return chunk_rows_ * row_bytes_; }

  void flush() {
    if (pending_ == 0) return;
    const std::array<hsize_t, 2> size{rows_ + pending_, cols_}, start{rows_, 0}, count{pending_, cols_};
    check(H5Dset_extent(dataset_.get(), size.data()), "H5Dset_extent");
    static_assert(sizeof(int) == 4 && std::numeric_limits<double>::is_iec559, "the file's I32LE and F64LE");
    if (std::endian::native == std::endian::little && !filtered_) {
      // The buffer is a whole chunk in the file's (little-endian) types: written as it is, without
      // HDF5's chunk cache, fill and copy. Rows past the run are zero, HDF5's fill value.
      std::fill(buffer_.begin() + static_cast<std::ptrdiff_t>(pending_ * row_bytes_), buffer_.end(), 0);
      check(H5Dwrite_chunk(dataset_.get(), H5P_DEFAULT, 0, start.data(), buffer_.size(), buffer_.data()),
            "H5Dwrite_chunk");
      rows_ += pending_;
      pending_ = 0;
      return;
    }
    Handle file_space(checked(H5Dget_space(dataset_.get()), "H5Dget_space"), H5Sclose);
    check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
          "H5Sselect_hyperslab");
    Handle mem_space(checked(H5Screate_simple(rank_, count.data(), nullptr), "H5Screate_simple"), H5Sclose);
    check(H5Dwrite(dataset_.get(), mem_type_, mem_space.get(), file_space.get(), H5P_DEFAULT, buffer_.data()),
          "H5Dwrite");
    rows_ += pending_;
    pending_ = 0;
  }

 private:
  hsize_t cols_;
  hid_t mem_type_;
  int rank_;
  hsize_t chunk_rows_;
  // Bytes per row, fixed at creation: H5T_NATIVE_DOUBLE is a macro that calls H5open(), too dear
  // to evaluate per row.
  std::size_t row_bytes_;
  bool filtered_;  // shuffle and deflate
  Handle dataset_;
  std::vector<unsigned char> buffer_;  // one chunk: chunk_rows_ rows, the first pending_ in use
  hsize_t rows_ = 0, pending_ = 0;
};

}  // namespace

void write_case_attributes(long long location, const CaseConfig& config) {
  const hid_t root = location;
  set_attribute(root, "program", std::string("deltasim"));
  set_attribute(root, "version", std::string(kVersion));
  set_attribute(root, "case_name", config.name);
  set_attribute(root, "case_source", config.source);
  set_attribute(root, "case_text", config.text);
  set_attribute(root, "overrides", config.overrides.empty() ? std::vector<std::string>{""} : config.overrides);
  set_attribute(root, "variant", std::string(to_string(config.model.variant)));
  set_attribute(root, "alpha", config.model.alpha);
  const SolverConfig solver = resolved_solver(config);  // what the run uses (integrator auto resolved)
  set_attribute(root, "formulation", std::string(to_string(solver.formulation)));
  set_attribute(root, "integrator", std::string(to_string(solver.integrator)));
  if (solver.arkode_order) set_attribute(root, "arkode_order", static_cast<long long>(*solver.arkode_order));
  set_attribute(root, "linear_solver", std::string(to_string(config.solver.linear_solver)));
  set_attribute(root, "rtol", config.solver.rtol);
  set_attribute(root, "atol_position", config.solver.position_atol());
  set_attribute(root, "atol_angle", config.solver.angle_atol());
  set_attribute(root, "atol_velocity", config.solver.velocity_atol());
  set_attribute(root, "atol_multiplier", config.solver.multiplier_atol());
  set_attribute(root, "multipliers_in_error_test", static_cast<long long>(config.solver.multipliers_in_error_test));
  // Geometry, for animations: a scalar where the three chains agree, else one value per chain.
  const RobotConfig& robot = config.robot;
  for (const auto& [name, value] : {std::pair{"upper_arm_length", &robot.upper_arm_length},
                                    {"forearm_length", &robot.forearm_length},
                                    {"base_radius", &robot.base_radius},
                                    {"platform_radius", &robot.platform_radius},
                                    {"chain_angles", &robot.chain_angles}}) {
    if (value->uniform())
      set_attribute(root, name, (*value)[0]);
    else
      set_attribute(root, name, to_vec3(*value));
  }
  set_attribute(root, "duration", config.simulation.duration);
  set_attribute(root, "output_interval", config.output.interval);
  set_attribute(root, "output_compression", std::string(name_of(kCompressionNames, config.output.compression)));
}

namespace {

/// The resolved drive data on /drive, named by their case keys (drive.motor.resistance is
/// `motor.resistance`). A per-arm number is a scalar when the three arms agree, else three.
void write_drive_attributes(hid_t run, const DriveConfig& d) {
  Handle drive(checked(H5Gopen2(run, "drive", H5P_DEFAULT), "H5Gopen2 drive"), H5Gclose);
  const hid_t g = drive.get();
  set_attribute(g, "mode", std::string(to_string(d.mode)));
  const CurrentLoopConfig& c = d.current_loop;
  const PositionLoopConfig& p = d.position_loop;
  auto per_arm = [g](const char* name, auto of_arm) {
    const Vec3 v(of_arm(0), of_arm(1), of_arm(2));
    if (v[0] == v[1] && v[1] == v[2])
      set_attribute(g, name, v[0]);
    else
      set_attribute(g, name, v);
  };
  // (pairs, not structured bindings: clang 14 cannot capture a binding in a lambda)
  for (const auto& entry : {std::pair{"motor.resistance", &MotorConfig::resistance},
                            {"motor.inductance", &MotorConfig::inductance},
                            {"motor.torque_constant", &MotorConfig::torque_constant},
                            {"motor.back_emf_constant", &MotorConfig::back_emf_constant},
                            {"motor.rotor_inertia", &MotorConfig::rotor_inertia},
                            {"motor.rated_current", &MotorConfig::rated_current},
                            {"motor.max_speed", &MotorConfig::max_speed},
                            {"motor.winding_thermal_resistance", &MotorConfig::winding_thermal_resistance},
                            {"motor.winding_time_constant", &MotorConfig::winding_time_constant},
                            {"motor.housing_thermal_resistance", &MotorConfig::housing_thermal_resistance},
                            {"motor.housing_time_constant", &MotorConfig::housing_time_constant},
                            {"motor.resistance_temperature", &MotorConfig::resistance_temperature},
                            {"motor.max_winding_temperature", &MotorConfig::max_winding_temperature}}) {
    const auto field = entry.second;
    per_arm(entry.first, [&d, field](int i) { return d.motors[i].*field; });
  }
  per_arm("motor.rated_torque", [&d](int i) { return d.rated_torque(i); });  // resolved: what the margins used
  per_arm("motor.peak_torque", [&d](int i) { return d.peak_torque(i); });
  for (const auto& entry : {std::pair{"gearbox.ratio", &GearboxConfig::ratio},
                            {"gearbox.efficiency", &GearboxConfig::efficiency},
                            {"gearbox.power_smoothing", &GearboxConfig::power_smoothing},
                            {"gearbox.viscous", &GearboxConfig::viscous},
                            {"gearbox.coulomb", &GearboxConfig::coulomb},
                            {"gearbox.coulomb_speed", &GearboxConfig::coulomb_speed},
                            {"gearbox.inertia", &GearboxConfig::inertia}}) {
    const auto field = entry.second;
    per_arm(entry.first, [&d, field](int i) { return d.gearboxes[i].*field; });
  }
  for (const auto& entry : {std::pair{"gearbox.rated_torque", &GearboxConfig::rated_torque},
                            {"gearbox.peak_torque", &GearboxConfig::peak_torque}}) {
    const auto field = entry.second;  // where rated: NaN on an arm whose gearbox is not
    if (std::any_of(d.gearboxes.begin(), d.gearboxes.end(),
                    [field](const GearboxConfig& box) { return (box.*field).has_value(); }))
      per_arm(entry.first, [&d, field](int i) { return (d.gearboxes[i].*field).value_or(std::nan("")); });
  }
  set_attribute(g, "ambient_temperature", d.ambient_temperature);
  set_attribute(g, "thermal", static_cast<long>(d.thermal ? 1 : 0));
  set_attribute(g, "current_loop.bandwidth", c.bandwidth);
  per_arm("current_loop.kp",
          [&](int i) { return c.proportional_gain(d.motors[i]); });  // as used: each arm's L wc unless given
  per_arm("current_loop.ki", [&](int i) { return c.integral_gain(d.motors[i]); });
  set_attribute(g, "current_loop.voltage_limit", c.voltage_limit);
  set_attribute(g, "current_loop.current_limit", c.current_limit);
  if (d.mode == DriveMode::position)
    for (auto [name, value] : {std::pair{"position_loop.kp", p.kp},
                               {"position_loop.ki", p.ki},
                               {"position_loop.kd", p.kd},
                               {"position_loop.velocity_feedforward", p.velocity_feedforward},
                               {"position_loop.sample_rate", p.sample_rate}})
      set_attribute(g, name, value);
  set_attribute(g, "regenerative_supply", static_cast<long long>(d.regenerative_supply));
}

}  // namespace

struct Hdf5Writer::Impl {
  std::unique_ptr<Hdf5File> owned;  // when the writer made the file itself
  Hdf5File* file = nullptr;
  Handle group;  // where the run goes: the root, or one group per run
  bool at_root = true;
  Handle state, input, diagnostics, solver;
  std::vector<Series> series;  // in the order write() fills them
  std::vector<Series> extra;   // add_series()
  std::vector<Handle> extra_groups;
  hsize_t chunk_rows = kMaxChunkRows;
  OutputCompression compression = OutputCompression::none;
  bool finished = false;
  // A chunk of every series was completed by the last sample: flush before the next one, when
  // the series written beside the samples (add_series) have their rows too.
  bool checkpoint_due = false;
  long written = 0;
  double last_t = 0, last_full_t = 0;
  // Series that only some runs have, created with their first sample (indices into `extra`).
  std::optional<std::size_t> current, voltage, shaft_torque, shaft_speed, winding_temperature, reference, acceleration;
  DriveConfig drive;  // written as /drive's attributes, so the energy balance can be redone from the file

  enum : std::size_t { kTime, kQ, kV, kLambda, kTau, kConstraint, kConstraintVelocity, kEnergy, kOrder, kStep };

  void flush_all() {
    try {
      for (auto& s : series) s.flush();
      for (auto& s : extra) s.flush();
    } catch (const OutputError& e) {
      throw OutputError(fmt::format("writing '{}' failed (the disk may be full): {}", file->path(), e.what()));
    }
    file->flush();
  }

  /// The file on disk now holds every complete chunk; t_end and samples say how far it goes. One
  /// commit (Hdf5File::checkpoint): a kill before it returns to the previous checkpoint, after it
  /// to this one, and at either the datasets have exactly `samples` rows.
  void checkpoint() {
    checkpoint_due = false;
    set_attribute(group.get(), "t_end", last_full_t);
    set_attribute(group.get(), "samples", static_cast<long>(series[kTime].rows()));
    // Without crash safety the same one flush: the same bytes either way.
    if (file->crash_safe()) {
      file->checkpoint(room());
    } else {
      file->flush();
    }
  }

  unsigned long long room() const {
    unsigned long long chunks = 0;
    for (const auto& s : series) chunks += s.chunk_bytes();
    for (const auto& s : extra) chunks += s.chunk_bytes();
    return 2 * chunks + kMetadataRoom;
  }

  void open(const std::string& group_name, const CaseConfig& config) {
    const hid_t file_id = file->id();
    at_root = group_name.empty();
    group = at_root ? Handle(checked(H5Gopen2(file_id, "/", H5P_DEFAULT), "H5Gopen2"), H5Gclose)
                    : make_group(file_id, group_name.c_str());
    const hid_t root = group.get();
    drive = config.drive;
    write_case_attributes(root, config);
    if (!at_root) {
      set_attribute(root, "status", std::string("incomplete"));
      set_attribute(root, "failure", std::string("the run did not finish (interrupted or still running)"));
    }
    state = make_group(root, "state");
    input = make_group(root, "input");
    diagnostics = make_group(root, "diagnostics");
    solver = make_group(root, "solver");
    const hid_t D = H5T_NATIVE_DOUBLE;
    // Chunks no larger than the run: small runs stay small files.
    const double expected = config.simulation.duration / config.output.interval + 1.0;
    const hsize_t R = static_cast<hsize_t>(std::clamp(expected, 16.0, static_cast<double>(kMaxChunkRows)));
    chunk_rows = R;
    compression = config.output.compression;
    // Names and units from the one table of sample datasets; order as in Impl's enum.
    auto add = [&](hid_t parent, const char* path, hid_t type) {
      const DatasetLayout& d = sample_dataset(path);
      const std::string name = d.path.substr(d.path.rfind('/') + 1);
      series.emplace_back(parent, name.c_str(), d.columns, d.units, type, d.columns.size() == 1, R,
                          config.output.compression);
    };
    add(root, "time", D);
    add(state.get(), "state/q", D);
    add(state.get(), "state/v", D);
    add(state.get(), "state/lambda", D);
    add(input.get(), "input/tau", D);
    add(diagnostics.get(), "diagnostics/constraint", D);
    add(diagnostics.get(), "diagnostics/constraint_velocity", D);
    add(diagnostics.get(), "diagnostics/energy", D);
    add(solver.get(), "solver/order", H5T_NATIVE_INT);
    add(solver.get(), "solver/step_size", D);
    set_attribute(root, "t_end", 0.0);
    set_attribute(root, "samples", 0L);
    file->checkpoint(room());
  }
};

Hdf5Writer::Hdf5Writer(const std::string& path, const CaseConfig& config, Hdf5Options options)
    : impl_(std::make_unique<Impl>()) {
  impl_->owned = std::make_unique<Hdf5File>(path, input_paths(config), options);
  impl_->file = impl_->owned.get();
  impl_->open("", config);
}

Hdf5Writer::Hdf5Writer(Hdf5File& file, const std::string& group, const CaseConfig& config)
    : impl_(std::make_unique<Impl>()) {
  impl_->file = &file;
  impl_->open(group, config);
}

Hdf5Writer::~Hdf5Writer() {
  if (!impl_->finished) {
    try {
      impl_->flush_all();
    } catch (...) {
      // Destructors must not throw; the status attribute already says "incomplete".
    }
  }
}

void Hdf5Writer::write(const Sample& s) {
  auto& S = impl_->series;
  if (impl_->checkpoint_due) impl_->checkpoint();
  const hsize_t rows_before = S[Impl::kTime].rows();
  S[Impl::kTime].append(std::array<double, 1>{s.t});
  ++impl_->written;
  impl_->last_t = s.t;
  if (S[Impl::kTime].rows() != rows_before) {
    impl_->checkpoint_due = true;
    impl_->last_full_t = s.t;
  }
  S[Impl::kQ].append(s.q);
  S[Impl::kV].append(s.v);
  S[Impl::kLambda].append(s.lambda);
  S[Impl::kTau].append(s.tau);
  S[Impl::kConstraint].append(s.constraint);
  S[Impl::kConstraintVelocity].append(s.constraint_velocity);
  S[Impl::kEnergy].append(std::array<double, 1>{s.energy});
  S[Impl::kOrder].append(std::array<int, 1>{s.order});
  S[Impl::kStep].append(std::array<double, 1>{s.step});
  Impl& m = *impl_;
  if (s.drive) {
    if (!m.current) {
      for (auto [id, path] :
           {std::pair{&m.current, "drive/current"}, std::pair{&m.voltage, "drive/voltage"},
            std::pair{&m.shaft_torque, "drive/shaft_torque"}, std::pair{&m.shaft_speed, "drive/shaft_speed"}})
        *id = add_series(path, sample_dataset(path).columns, sample_dataset(path).units);
    }
    write_series(*m.current, s.current.data());
    write_series(*m.voltage, s.voltage.data());
    write_series(*m.shaft_torque, s.shaft_torque.data());
    write_series(*m.shaft_speed, s.shaft_speed.data());
  }
  if (s.thermal) {
    if (!m.winding_temperature) {
      const DatasetLayout& d = sample_dataset("drive/winding_temperature");
      m.winding_temperature = add_series(d.path, d.columns, d.units);
    }
    write_series(*m.winding_temperature, s.winding_temperature.data());
  }
  if (s.tracking) {
    if (!m.reference)
      m.reference =
          add_series("reference/q", sample_dataset("reference/q").columns, sample_dataset("reference/q").units);
    write_series(*m.reference, s.reference.data());
  }
  if (s.inverse) {
    if (!m.acceleration)
      m.acceleration = add_series("state/a", sample_dataset("state/a").columns, sample_dataset("state/a").units);
    write_series(*m.acceleration, s.acceleration.data());
  }
}

std::size_t Hdf5Writer::add_series(const std::string& path, const std::vector<std::string>& columns,
                                   const std::vector<std::string>& units) {
  Impl& m = *impl_;
  const auto slash = path.rfind('/');
  hid_t parent = m.group.get();
  if (slash != std::string::npos) {
    const std::string group = path.substr(0, slash);
    if (H5Lexists(m.group.get(), group.c_str(), H5P_DEFAULT) > 0) {
      m.extra_groups.emplace_back(checked(H5Gopen2(m.group.get(), group.c_str(), H5P_DEFAULT), "H5Gopen2"), H5Gclose);
    } else {
      m.extra_groups.push_back(make_group(m.group.get(), group.c_str()));
    }
    parent = m.extra_groups.back().get();
  }
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  m.extra.emplace_back(parent, name.c_str(), columns, units, H5T_NATIVE_DOUBLE, columns.size() == 1, m.chunk_rows,
                       m.compression);
  return m.extra.size() - 1;
}

void Hdf5Writer::write_series(std::size_t series, const double* row) {
  Series& s = impl_->extra.at(series);
  s.append_raw(row);
}

void Hdf5Writer::finish(const RunSummary& r) {
  Impl& m = *impl_;
  if (m.current) {
    const DatasetLayout& layout = event_layout();
    const std::size_t events = add_series(layout.path, layout.columns, layout.units);
    for (const ActuatorEvent& e : r.events) write_series(events, event_row(e).data());
    write_drive_attributes(m.group.get(), m.drive);
  }
  if (!r.payload_changes.empty()) {
    const DatasetLayout& layout = payload_event_layout();
    const std::size_t changes = add_series(layout.path, layout.columns, layout.units);
    for (const PayloadChange& c : r.payload_changes) write_series(changes, event_row(c).data());
  }
  m.flush_all();
  // The summary's figures, each where run_record.cpp's table places it.
  const hid_t group = m.group.get();
  for (const SummaryField& f : summary_fields()) {
    if (!f.in_file || !field_applies(f, m.reference.has_value(), m.current.has_value(), r.drive)) continue;
    const hid_t where = f.place == FieldPlace::solver        ? m.solver.get()
                        : f.place == FieldPlace::diagnostics ? m.diagnostics.get()
                                                             : group;
    const std::string name(f.name);
    std::visit([&](const auto& v) { set_attribute(where, name.c_str(), v); }, f.get(r));
  }
  if (m.at_root) {
    m.file->set_status(r.complete, r.failure);
  } else {
    set_attribute(group, "failure", r.failure);
    set_attribute(group, "status", std::string(r.complete ? "complete" : "incomplete"));
  }
  m.finished = true;
  if (m.owned) {
    // Every object of the file closed first: the file's close is then its real end (flush and
    // all), before the rename.
    m.series.clear();
    m.extra.clear();
    m.extra_groups.clear();
    for (Handle* h : {&m.state, &m.input, &m.diagnostics, &m.solver, &m.group}) h->reset();
    m.owned->close();
  } else {
    m.file->flush();
  }
}

long Hdf5Writer::samples_written() const { return impl_->written; }
double Hdf5Writer::last_time() const { return impl_->last_t; }
long Hdf5Writer::checkpoints() const { return impl_->file->checkpoints(); }

}  // namespace deltasim
