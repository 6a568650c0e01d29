// deltasim._core: the C++ library for Python. The Python package (python/deltasim/__init__.py)
// builds the user-facing API on these few calls. Long calls release the GIL, so Python threads
// run cases in parallel; errors become deltasim.Error and its subclasses, with the same message.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "deltasim/app/commands.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/config/catalog.hpp"
#include "deltasim/error.hpp"
#include "deltasim/integrator/solver_workspace.hpp"
#include "deltasim/output/output_error.hpp"
#include "deltasim/output/recover.hpp"
#include "deltasim/simulation/case_warnings.hpp"
#include "deltasim/simulation/run_record.hpp"
#include "deltasim/simulation/sample_layout.hpp"
#include "deltasim/study/size.hpp"
#include "deltasim/study/sweep.hpp"
#include "deltasim/version.hpp"

namespace py = pybind11;
using namespace deltasim;

namespace {

/// A parsed and validated case: immutable; a changed key makes a new one (Python's Case does).
struct PyCase {
  CaseConfig config;
};

/// Solver memory a Python caller keeps across runs (deltasim.SolverWorkspace); one run at a time
/// (a second thread using it at once gets an error, not a data race).
struct PyWorkspace {
  SolverWorkspace workspace;
  std::atomic<bool> busy{false};
};

/// A run kept in memory, with the case it ran.
struct PyRun {
  std::shared_ptr<const PyCase> source;
  RunResult result;
};

/// Every field of run_record.cpp's table, by its one name (per-motor figures as lists).
py::dict summary_dict(const RunSummary& r) {
  py::dict d;
  for (const SummaryField& f : summary_fields())
    std::visit(
        [&](const auto& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, Vec3>)
            d[py::str(std::string(f.name))] = std::vector<double>(v.data(), v.data() + 3);
          else
            d[py::str(std::string(f.name))] = v;
        },
        f.get(r));
  return d;
}

/// A study's counts (sweep and size); `feasible`: the designs ranked by a sizing search.
py::dict sweep_dict(const SweepSummary& s) {
  py::dict d;
  d["runs"] = s.runs;
  d["done"] = s.done;
  d["failed"] = s.failed;
  d["resumed"] = s.resumed;
  d["complete"] = s.complete;
  d["feasible"] = s.ranking.size();
  d["wall_seconds"] = s.wall_seconds;
  return d;
}

py::dict inverse_dict(const InverseSummary& s) {
  py::dict d;
  d["samples"] = s.samples;
  d["t_end"] = s.t_end;
  d["peak_torque"] = s.peak_torque;
  d["rms_torque"] = s.rms_torque;
  d["peak_rate"] = s.peak_rate;
  d["peak_current"] = s.peak_current;
  d["rms_current"] = s.rms_current;
  d["peak_voltage"] = s.peak_voltage;
  d["wall_seconds"] = s.wall_seconds;
  d["sizing"] = summary_dict(s.sizing);  // the needs' motor side, margins and verdict
  return d;
}

/// A one-column dataset is 1-D, as in the HDF5 file.
py::object dataset_array(const RunResult& r, const std::string& path) {
  Eigen::MatrixXd m = r.dataset(path);
  if (m.cols() == 1) return py::cast(Eigen::VectorXd(m.col(0)));
  return py::cast(std::move(m));
}

/// `f()` with the GIL released: long C++ work lets other Python threads run.
template <typename F>
auto without_gil(F&& f) {
  py::gil_scoped_release release;
  return f();
}

const DatasetLayout& layout_of(const std::string& path) {
  if (path == event_layout().path) return event_layout();
  return path == payload_event_layout().path ? payload_event_layout() : sample_dataset(path);
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "deltasim's C++ library; use the deltasim package, not this module";
  m.attr("__version__") = kVersion;

  // deltasim.Error is the base of every deliberate error (translators: most derived last; PyErr_SetString
  // works on pybind11 2.10 and 2.13, whose call operator on py::exception is deprecated).
  static py::exception<Error> error(m, "Error");
  static py::exception<InputError> input_error(m, "InputError", error.ptr());
  static py::exception<CaseError> case_error(m, "CaseError", input_error.ptr());
  static py::exception<CompareError> compare_error(m, "CompareError", input_error.ptr());
  static py::exception<StudyError> study_error(m, "StudyError", input_error.ptr());
  static py::exception<OutputError> output_error(m, "OutputError", error.ptr());
  static py::exception<SimulationError> simulation_error(m, "SimulationError", error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const CaseError& e) {
      PyErr_SetString(case_error.ptr(), e.what());
    } catch (const CompareError& e) {
      PyErr_SetString(compare_error.ptr(), e.what());
    } catch (const StudyError& e) {
      PyErr_SetString(study_error.ptr(), e.what());
    } catch (const InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const OutputError& e) {
      PyErr_SetString(output_error.ptr(), e.what());
    } catch (const SimulationError& e) {
      PyErr_SetString(simulation_error.ptr(), e.what());
    } catch (const Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });

  py::class_<PyCase, std::shared_ptr<PyCase>>(m, "CaseHandle")
      .def_property_readonly("name", [](const PyCase& c) { return c.config.name; })
      .def_property_readonly("source", [](const PyCase& c) { return c.config.source; })
      .def_property_readonly("text", [](const PyCase& c) { return c.config.text; })
      .def_property_readonly("overrides", [](const PyCase& c) { return c.config.overrides; })
      .def_property_readonly("duration", [](const PyCase& c) { return c.config.simulation.duration; })
      .def_property_readonly("warnings", [](const PyCase& c) { return case_warnings(c.config); });

  m.def(
      "load_case",
      [](const std::string& path, const std::vector<std::string>& overrides) {
        return std::make_shared<PyCase>(PyCase{load_case(path, overrides)});
      },
      py::arg("path"), py::arg("overrides"));

  py::class_<PyRun, std::shared_ptr<PyRun>>(m, "RunHandle")
      .def("dataset_paths", [](const PyRun& r) { return r.result.dataset_paths(); })
      .def("dataset", [](const PyRun& r, const std::string& path) { return dataset_array(r.result, path); })
      .def("columns", [](const PyRun&, const std::string& path) { return layout_of(path).columns; })
      .def("units", [](const PyRun&, const std::string& path) { return layout_of(path).units; })
      .def("summary", [](const PyRun& r) { return summary_dict(r.result.summary); })
      .def("printout",
           [](const PyRun& r) {
             return summary_printout(r.result.summary, printout_context(r.source->config, r.result.summary));
           })
      .def(
          "write_hdf5",
          [](const PyRun& r, const std::string& path) { write_run_file(r.source->config, r.result, path); },
          py::arg("path"), py::call_guard<py::gil_scoped_release>());

  py::class_<PyWorkspace>(m, "SolverWorkspace")
      .def(py::init<>())
      .def_property_readonly("reuses", [](const PyWorkspace& w) { return w.workspace.reuses(); })
      .def("release", [](PyWorkspace& w) {
        if (w.busy) throw InputError("this SolverWorkspace is in use by a run");
        w.workspace.release();
      });

  m.def(
      "run",
      [](const std::shared_ptr<const PyCase>& c, PyWorkspace* w) {
        auto run = std::make_shared<PyRun>();
        run->source = c;
        if (w && w->busy.exchange(true))
          throw InputError("this SolverWorkspace is in use by another run: give each thread its own");
        struct Free {
          PyWorkspace* w;
          ~Free() {
            if (w) w->busy = false;
          }
        } free_it{w};
        run->result = without_gil([&] { return run_in_memory(c->config, {}, nullptr, w ? &w->workspace : nullptr); });
        return run;
      },
      py::arg("case"), py::arg("workspace") = nullptr);

  m.def(
      "run_to_file",
      [](const std::shared_ptr<const PyCase>& c, const std::string& path) {
        return summary_dict(without_gil([&] { return run_to_file(c->config, path); }));
      },
      py::arg("case"), py::arg("path"));

  m.def(
      "inverse_to_file",
      [](const std::shared_ptr<const PyCase>& c, const std::string& path) {
        return inverse_dict(without_gil([&] { return inverse_to_file(c->config, path); }));
      },
      py::arg("case"), py::arg("path"));

  m.def(
      "drift_to_file",
      [](const std::shared_ptr<const PyCase>& c, const std::string& formulations, const std::string& path) {
        const auto rows = without_gil([&] { return drift_to_file(c->config, formulations, path); });
        return format_drift_table(rows, drift_reference(c->config));
      },
      py::arg("case"), py::arg("formulations"), py::arg("path"));

  m.def(
      "workspace_to_file",
      [](const std::shared_ptr<const PyCase>& c, int resolution, const std::string& path) {
        const WorkspaceMap map =
            without_gil([&] { return workspace_to_file(c->config, WorkspaceGrid{resolution}, path); });
        py::dict d;
        d["resolution"] = resolution;
        d["reachable_points"] = map.reachable_points();
        d["reachable_fraction"] = map.reachable_fraction();
        d["reachable_volume"] = map.reachable_volume();
        return d;
      },
      py::arg("case"), py::arg("resolution"), py::arg("path"));

  m.def(
      "sweep",
      [](const std::string& study_file, const std::string& case_file, const std::vector<std::string>& vary,
         const std::string& output, int threads, bool resume, const std::string& csv, bool wall_time) {
        const StudyDefinition study =
            study_file.empty() ? study_from_arguments(case_file, vary) : load_study(study_file);
        SweepOptions options;
        options.threads = threads;
        options.resume = resume;
        options.csv = csv;
        options.wall_time = wall_time;
        return sweep_dict(without_gil([&] { return sweep_to_file(study, output, options); }));
      },
      py::arg("study_file"), py::arg("case_file"), py::arg("vary"), py::arg("output"), py::arg("threads"),
      py::arg("resume"), py::arg("csv"), py::arg("wall_time"));

  m.def(
      "size",
      [](const std::string& case_file, const SizeOptions& search, const std::string& output, int threads, bool resume,
         bool wall_time) {
        SweepOptions options;
        options.threads = threads;
        options.resume = resume;
        options.wall_time = wall_time;
        return sweep_dict(without_gil([&] { return size_to_file(case_file, search, output, options); }));
      },
      py::arg("case_file"), py::arg("search"), py::arg("output"), py::arg("threads"), py::arg("resume"),
      py::arg("wall_time"));

  py::class_<SizeOptions>(m, "SizeOptions")
      .def(py::init<>())
      .def_readwrite("motors", &SizeOptions::motors)
      .def_readwrite("gearboxes", &SizeOptions::gearboxes)
      .def_readwrite("ratios", &SizeOptions::ratios)
      .def_readwrite("vary", &SizeOptions::vary)
      .def_readwrite("set", &SizeOptions::set)
      .def_readwrite("objective", &SizeOptions::objective)
      .def_readwrite("top", &SizeOptions::top)
      .def_readwrite("prune", &SizeOptions::prune)
      .def_readwrite("threads", &SizeOptions::threads);

  m.def(
      "read_catalog",
      [](const std::string& path, bool motors) {
        const Catalog c =
            path.empty() ? (motors ? bundled_motor_catalog() : bundled_gearbox_catalog()) : load_catalog(path);
        py::list out;
        for (const CatalogEntry& e : motors ? c.motors : c.gearboxes) {
          py::dict d;
          d["name"] = e.name;
          d["mass"] = e.mass;
          d["price"] = e.price ? py::cast(*e.price) : py::none();
          d["rotor_inertia"] = e.rotor_inertia;
          if (!motors) d["ratios"] = e.ratios;
          py::dict keys;
          for (const auto& [key, value] : e.keys) keys[py::str(key)] = value;
          d["keys"] = keys;
          d["line"] = e.line;
          out.append(d);
        }
        return py::make_tuple(c.source, out);
      },
      py::arg("path"), py::arg("motors"));

  m.def(
      "recover",
      [](const std::string& path) {
        const RecoveredFile r = recover_partial(path);
        py::dict d;
        d["restored_blocks"] = r.restored_blocks;
        d["status"] = r.status;
        d["samples"] = r.samples;
        d["t_end"] = r.t_end;
        return d;
      },
      py::arg("path"));

  m.def(
      "compare_files",
      [](const std::string& run, const std::string& reference, const std::vector<std::string>& signals,
         const std::string& tolerance_file, std::optional<std::vector<double>> tolerance, const std::string& report) {
        CompareRequest request{run, reference, {}, tolerance_file, signals, report};
        if (tolerance) {
          if (tolerance->size() != 4) throw CompareError("tolerance: expected (relative, range, absolute, time)");
          request.tolerance = TubeTolerance{(*tolerance)[0], (*tolerance)[1], (*tolerance)[2], (*tolerance)[3]};
        }
        const CompareResult result = without_gil([&] { return compare_files(request); });
        py::list failed;
        for (const SignalVerdict& v : result.signals)
          if (!v.pass) failed.append(v.name);
        return py::make_tuple(result.pass, format_compare_summary(result), failed, result.signals.size());
      },
      py::arg("run"), py::arg("reference"), py::arg("signals"), py::arg("tolerance_file"), py::arg("tolerance"),
      py::arg("report"));
}
