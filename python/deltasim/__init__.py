"""deltasim from Python: load a case, change its keys, run it in this process, read any file
the CLI writes.

    import deltasim
    case = deltasim.load_case("cases/report-pd.toml", set={"robot.forearm_length": 0.7})
    r = deltasim.run(case)              # in memory; the GIL is released while it integrates
    r.time, r["state/q"], r.summary     # numpy arrays by HDF5 path, summary figures
    r.to_hdf5("out.h5")                 # the file `deltasim run` writes, to the bit
    deltasim.read("out.h5")             # any run, inverse, drift or compare-report file

`read` needs only h5py and numpy (Debian's python3-h5py); everything else needs the compiled
module `deltasim._core` (built into build/python/ by CMake). Use /usr/bin/python3 on Debian.
See docs/python.md.
"""
from __future__ import annotations

import math
import os
import re
import tempfile
import tomllib

from collections.abc import Iterable, Mapping
from typing import Any, Callable

import numpy as np

__all__ = ["__version__", "find_executable", "Case", "Result", "SolverWorkspace", "CompareOutcome", "load_case", "run", "inverse", "drift", "workspace", "compare", "sweep", "size",
           "read", "read_catalog", "recover",
           "Error", "InputError", "CaseError", "CompareError", "StudyError", "OutputError", "SimulationError"]


def find_executable(given: str | os.PathLike[str] | None = None) -> str | None:
    """The `deltasim` executable the plot scripts call: `given`, else $DELTASIM_EXE, else the
    repository's build/deltasim (beside the source tree this package was imported from), else
    `deltasim` on PATH; None when none of them is an executable file."""
    import shutil
    here = os.path.dirname(os.path.abspath(__file__))
    for candidate in (given, os.environ.get("DELTASIM_EXE"), os.path.join(here, "..", "..", "build", "deltasim"),
                      shutil.which("deltasim")):
        if candidate and os.path.isfile(candidate) and os.access(candidate, os.X_OK):
            return os.fspath(candidate)
    return None


def _lib() -> Any:
    from . import _core as core  # only here: reading files works without the compiled module
    return core


class _Missing(Exception):
    pass


def _source_tree_version() -> str:
    """The project's version from the CMakeLists.txt beside this package's source (the plot
    scripts import it from python/ without the compiled module)."""
    cmake = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "CMakeLists.txt")
    try:
        with open(cmake, encoding="utf-8") as f:
            found = re.search(r"project\(deltasim\s+VERSION\s+([0-9.]+)", f.read())
    except OSError:
        found = None
    return found.group(1) if found else "unknown"


try:  # written by CMake beside the package in the build and install trees
    from ._version import __version__
except ImportError:
    __version__ = _source_tree_version()

try:
    from ._core import Error, InputError, CaseError, CompareError, StudyError, OutputError, SimulationError  # noqa: F401
except ImportError:  # reading only; the library's errors cannot occur without it
    class Error(Exception):
        pass

    class InputError(Error):
        pass

    class CaseError(InputError):
        pass

    class CompareError(InputError):
        pass

    class StudyError(InputError):
        pass

    class OutputError(Error):
        pass

    class SimulationError(Error):
        pass


# One row per event, not per sample: never cut to a killed run's `samples` rows.
_EVENT_TABLES = ("drive/events", "payload/events")

_KEY = re.compile(r"[A-Za-z0-9_]+(\.[A-Za-z0-9_]+)*(\[[012]\])?")  # [i]: one chain's or arm's element


def _checked_key(key: object) -> str:
    """A dotted case key, or CaseError: text after a key ("model.alpha=0.9 #") would set another
    value than the one asked for."""
    if not isinstance(key, str) or not _KEY.fullmatch(key):
        raise CaseError(f"{key!r} is not a case key (names of letters, digits and '_' between dots, e.g. model.alpha, "
                        "or one chain's element, e.g. robot.forearm_length[2])")
    return key


def _with_value(overrides: Mapping[str, Any], key: str, value: Any) -> dict[str, Any]:
    """`overrides` with key set last, as the CLI applies --set in order: a whole key drops the
    elements set before it (KEY[i]), and a key set again moves to the end."""
    out = {k: v for k, v in overrides.items() if k != key and not (k.startswith(key + "[") and k.endswith("]"))}
    out[key] = value
    return out


def _toml_value(value: Any) -> str:
    """A Python value as the TOML text a --set argument takes."""
    if isinstance(value, np.generic):
        value = value.item()  # before float: np.float64 is a float whose repr is not TOML
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return repr(value)  # the case parser rejects it with the key's name
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_value(v.item() if isinstance(v, np.generic) else v) for v in value) + "]"
    if isinstance(value, np.generic):
        return _toml_value(value.item())
    raise TypeError(f"cannot write {type(value).__name__} as a case value")


class Case:
    """A validated case file with overrides. Keys read as the file and the overrides give them.

    A Case is mutable: `case[key] = value` changes this case in place and re-validates the whole
    case first (deltasim.CaseError names the key, and the case stays as it was). Its path is
    fixed. `with_values` makes a changed copy and leaves this one alone; a run holds the case as
    it was when the run started."""

    def __init__(self, path: str | os.PathLike[str], overrides: Mapping[str, Any] | None = None) -> None:
        self._path = os.fspath(path)
        self._overrides = dict(overrides or {})
        self._handle = _lib().load_case(self._path, self._arguments())

    def _arguments(self) -> list[str]:
        return [f"{_checked_key(k)}={_toml_value(v)}" for k, v in self._overrides.items()]

    @property
    def path(self) -> str:
        return self._path

    @property
    def name(self) -> str:
        return self._handle.name

    @property
    def text(self) -> str:
        return self._handle.text

    @property
    def warnings(self) -> list[str]:
        """What `deltasim run` warns about this case (a trajectory nothing follows, a duration
        that cuts the motion or holds long after it): a list of sentences, empty when none."""
        return list(self._handle.warnings)

    @property
    def overrides(self) -> dict[str, Any]:
        return dict(self._overrides)

    def _file_value(self, key: str) -> Any:
        node = tomllib.loads(self._handle.text)
        for part in key.split("."):
            if not isinstance(node, dict) or part not in node:
                raise _Missing(key)
            node = node[part]
        return node

    def __getitem__(self, key: str) -> Any:
        if key in self._overrides:
            return self._overrides[key]
        element = re.fullmatch(r"(.*)\[([012])\]", key)
        if element:  # one chain's or arm's value: of the whole key's array, or its one number
            whole = self[element.group(1)]
            return whole[int(element.group(2))] if isinstance(whole, list) else whole
        try:
            return self._file_value(key)
        except _Missing:
            raise KeyError(f"{key}: not set in {self.path} (its default applies: docs/case-format.md)") from None

    def __setitem__(self, key: str, value: Any) -> None:
        overrides = _with_value(self._overrides, key, value)
        handle = _lib().load_case(self._path, [f"{_checked_key(k)}={_toml_value(v)}" for k, v in overrides.items()])
        self._overrides, self._handle = overrides, handle

    def __contains__(self, key: object) -> bool:
        if not isinstance(key, str):
            return False
        try:
            self[key]
            return True
        except KeyError:
            return False

    def with_values(self, values: Mapping[str, Any]) -> Case:
        """A new case: this one with more keys changed."""
        merged = dict(self._overrides)
        for key, value in values.items():
            merged = _with_value(merged, key, value)
        return Case(self._path, merged)

    def __repr__(self) -> str:
        return f"deltasim.Case({self._path!r}, {self._overrides!r})"


def load_case(path: str | os.PathLike[str], set: Mapping[str, Any] | None = None) -> Case:  # noqa: A002 (the CLI's name)
    """Read and validate a case file; `set` maps dotted keys to values, like --set."""
    return Case(path, set)


class Result:
    """A run, inverse-dynamics, drift or compare-report result: datasets by HDF5 path as numpy
    arrays (1-D where the file has one column), their column names and units, the attributes, and
    the summary figures. Drift files hold one Result per formulation: r.group("index1")."""

    def __init__(self, datasets: dict[str, np.ndarray], columns: dict[str, list[str]], units: dict[str, list[str]],
                 attrs: dict[str, Any], groups: dict[str, Result] | None = None, summary: dict[str, Any] | None = None,
                 run_handle: Any = None, path: str | None = None, group_attrs: dict[str, dict[str, Any]] | None = None) -> None:
        self._datasets = datasets
        self._columns = columns
        self._units = units
        self.attrs = attrs
        self.group_attrs = group_attrs or {}  # "solver" -> its attributes, ...
        self._groups = groups or {}
        self._summary = summary
        self._run = run_handle
        self.path = path

    @property
    def datasets(self) -> list[str]:
        return list(self._datasets)

    def __getitem__(self, path: str) -> np.ndarray:
        return self._datasets[path.lstrip("/")]

    def __contains__(self, path: object) -> bool:
        return isinstance(path, str) and path.lstrip("/") in self._datasets

    @property
    def time(self) -> np.ndarray:
        return self["time"]

    def columns(self, path: str) -> list[str]:
        return list(self._columns.get(path.lstrip("/"), []))

    def units(self, path: str) -> list[str]:
        return list(self._units.get(path.lstrip("/"), []))

    def column(self, path: str, name: str) -> np.ndarray:
        """One column of a dataset by its name: r.column("state/q", "phi1")."""
        values = self[path]
        names = self.columns(path)
        if values.ndim == 1:
            if names and name not in names:
                raise KeyError(f"{path} has the column {names[0]!r}, not {name!r}")
            return values
        return values[:, names.index(name)]

    @property
    def summary(self) -> dict[str, Any]:
        """Summary figures: from the run for an in-memory result, from the attributes for a file."""
        if self._summary is not None:
            return dict(self._summary)
        out = dict(self.attrs)
        for group in ("solver", "diagnostics"):
            out.update(self.group_attrs.get(group, {}))
        return out

    @property
    def printout(self) -> list[str]:
        """The lines `deltasim run` prints after its first, from the run record's table (each
        figure on its line with its label and shown unit); for runs made in this process."""
        if self._run is None:
            raise Error("only a run made in this process has the printout (a file has its summary: r.summary)")
        return list(self._run.printout())

    @property
    def complete(self) -> bool:
        if self._summary is not None:
            return bool(self._summary["complete"])
        return self.attrs.get("status") == "complete"

    @property
    def label(self) -> str:
        """A title for plots: case name, variant and formulation."""
        a = self.attrs
        return f"{a.get('case_name', '?')} ({a.get('variant', '?')}, {a.get('formulation', '?')})"

    def drive_data(self, key: str) -> np.ndarray:
        """A /drive datum of a file by its case key, per arm: r.drive_data("gearbox.ratio") is three
        numbers, arm 1..3 (the file holds one number where the arms agree, three where they differ)."""
        value = self.group_attrs["drive"][key]
        return np.broadcast_to(np.asarray(value, dtype=float), (3,)).copy()

    @property
    def groups(self) -> list[str]:
        return list(self._groups)

    def group(self, name: str) -> Result:
        return self._groups[name]

    def __repr__(self) -> str:
        where = repr(self.path) if self.path is not None else "in memory"
        status = "complete" if self.complete else "incomplete"
        rows = len(self._datasets["time"]) if "time" in self._datasets else None
        parts = [where, status]
        if rows is not None:
            parts.append(f"{rows} samples")
        parts.append(f"{len(self._datasets)} datasets")
        if self._groups:
            parts.append("groups " + ", ".join(self._groups))
        return f"<deltasim.Result {'; '.join(parts)}>"

    def to_hdf5(self, path: str | os.PathLike[str]) -> None:
        """Write the run as `deltasim run` would: byte for byte the same file."""
        if self._run is None:
            raise Error("only a run made in this process can be written (a read file is already a file)")
        self._run.write_hdf5(os.fspath(path))


def _from_handle(handle: Any) -> Result:
    datasets, columns, units = {}, {}, {}
    for p in handle.dataset_paths():
        datasets[p] = handle.dataset(p)
        columns[p] = handle.columns(p)
        units[p] = handle.units(p)
    return Result(datasets, columns, units, {}, summary=handle.summary(), run_handle=handle)


class SolverWorkspace:
    """Solver memory kept from one run to the next: `run(case, workspace=ws)` starts on the IDA
    memory the last run on `ws` left (same size and linear solver), with the numbers of a fresh
    start and less set-up. One run at a time: give each thread its own."""

    def __init__(self) -> None:
        self._handle = _lib().SolverWorkspace()

    @property
    def reuses(self) -> int:
        """How many runs have started on memory an earlier run left here."""
        return int(self._handle.reuses)

    def release(self) -> None:
        """Free the memory it holds (the next run on it starts fresh)."""
        self._handle.release()

    def __repr__(self) -> str:
        return f"deltasim.SolverWorkspace(reuses={self.reuses})"


def run(case: Case, workspace: SolverWorkspace | None = None) -> Result:
    """Simulate the case in this process; returns a Result (also when the run failed part-way:
    r.complete is False and r.summary["failure"] says why). A loop that keeps a SolverWorkspace
    and passes it to every run saves IDA's set-up from the second run on."""
    return _from_handle(_lib().run(case._handle, workspace._handle if workspace is not None else None))


def _through_file(write: Callable[[str], Any], path: str | os.PathLike[str] | None) -> Result:
    if path is not None:
        write(os.fspath(path))
        return read(path)
    with tempfile.TemporaryDirectory(prefix="deltasim-") as tmp:
        target = os.path.join(tmp, "result.h5")
        write(target)
        return read(target)


def inverse(case: Case, path: str | os.PathLike[str] | None = None) -> Result:
    """Inverse dynamics along the case's trajectory (deltasim inverse); written to `path` if given."""
    return _through_file(lambda p: _lib().inverse_to_file(case._handle, p), path)


def drift(case: Case, formulations: Iterable[str] | None = None, path: str | os.PathLike[str] | None = None) -> Result:
    """The drift study (deltasim drift): r.group(name) per formulation, r["drift_table"]."""
    names = ",".join(formulations) if formulations else ""
    return _through_file(lambda p: _lib().drift_to_file(case._handle, names, p), path)


def workspace(case: Case | str | os.PathLike[str], resolution: int = 41,
              output: str | os.PathLike[str] | None = None) -> Result:
    """The reachable workspace of the case's robot on resolution^3 grid points (deltasim
    workspace; docs/workspace.md): r["x"], r["y"], r["z"], r["reachable"] (nx x ny x nz, 1 where
    reachable), r["condition_number"], r["serial_distance"], r["parallel_distance"] (NaN where
    unreachable), r["holding_torque"] (nx x ny x nz x 3, N m), r.attrs["reachable_volume"] (m^3).
    `case` is a Case or a case file path; written to `output` if given."""
    if not isinstance(case, Case):
        case = Case(case)
    return _through_file(lambda p: _lib().workspace_to_file(case._handle, int(resolution), p), output)


class CompareOutcome:
    """A tube comparison's verdict: true when every signal passes; `failed` names the others,
    `count` is how many were compared and `text` is what the CLI prints."""

    def __init__(self, passed: bool, text: str, failed: Iterable[str], count: int) -> None:
        self.passed, self.text, self.failed, self.count = passed, text, list(failed), count

    def __bool__(self) -> bool:
        return bool(self.passed)

    def __repr__(self) -> str:
        return f"CompareOutcome(passed={self.passed}, signals={self.count}, failed={self.failed})"


def compare(run_file: str | os.PathLike[str], reference_file: str | os.PathLike[str],
            signals: Iterable[str] | None = None, tolerances: str | os.PathLike[str] | None = None,
            relative: float | None = None, range: float | None = None,  # noqa: A002
            absolute: float | None = None, time: float | None = None,
            report: str | os.PathLike[str] | None = None) -> CompareOutcome:
    """Tube comparison of two files (deltasim compare). Tolerance arguments as the CLI's options
    (all four at once, with the CLI's defaults for those not given); `tolerances` a TOML file."""
    tube = None
    if any(v is not None for v in (relative, range, absolute, time)):
        tube = [1e-5 if relative is None else relative, 1e-5 if range is None else range,
                0.0 if absolute is None else absolute, 1e-6 if time is None else time]
    passed, text, failed, count = _lib().compare_files(os.fspath(run_file), os.fspath(reference_file),
                                                        list(signals or []), os.fspath(tolerances or ""), tube,
                                                        os.fspath(report or ""))
    return CompareOutcome(passed, text, failed, count)


def sweep(study: str | os.PathLike[str] | None = None, output: str | os.PathLike[str] = "study.h5",
          case: str | os.PathLike[str] | None = None, vary: Mapping[str, Iterable[Any]] | None = None, jobs: int = 0,
          resume: bool = False, csv: str | os.PathLike[str] | None = None, wall_time: bool = True) -> dict[str, Any]:
    """A design study (deltasim sweep): a study file, or `case` with `vary` = {key: [values]} for a
    full grid. Runs on `jobs` threads (0: every core); returns the summary; read(output) gives the
    table (r["runs/max_abs_tau"], r["runs/parameters/<key>"]). wall_time=False leaves out
    runs/wall_s, so that the file is the same to the byte on any machine."""
    if study is not None and (case is not None or vary):
        raise StudyError("sweep: give a study file, or case= with vary=, not both (the study file names its own case "
                         "and axes)")
    arguments = []
    for k, values in (vary or {}).items():
        literals = [_toml_value(v) for v in values]
        # The values travel as one "KEY=V1,V2" list: a value with a comma in its text (an array,
        # a string) would split into extra points.
        for v, text in zip(values, literals):
            if "," in text:
                raise StudyError(f"sweep: vary {_checked_key(k)}: the value {v!r} holds a comma; vary it from a "
                                 f"study file ([[grid]] values = [...]) instead")
        arguments.append(f"{_checked_key(k)}={','.join(literals)}")
    return _lib().sweep(os.fspath(study or ""), os.fspath(case or ""), arguments, os.fspath(output), int(jobs),
                        bool(resume), os.fspath(csv or ""), bool(wall_time))


def size(case: Case | str | os.PathLike[str], output: str | os.PathLike[str] = "size.h5",
         motors: str | os.PathLike[str] | None = None, gearboxes: str | os.PathLike[str] | None = None,
         ratios: Iterable[float] | None = None, vary: Mapping[str, Iterable[Any]] | None = None,
         objective: str = "mass", top: int = 5, prune: bool = True, jobs: int = 0, resume: bool = False,
         wall_time: bool = True) -> Result:
    """Choose the motor, gearbox and ratio (deltasim size; docs/sizing.md): every motor of the
    `motors` catalogue with every gearbox and ratio of `gearboxes` (None: the bundled ones), at
    each point of `vary` = {key: [values]}, pruned by the plan's needs, the rest simulated with
    drives in the loop on `jobs` threads. `case` is a case file or a Case (its values apply to
    every design). Returns read(output): r["ranking/motor"], r["ranking/gearbox"],
    r["ranking/ratio"], r["ranking/objective"], r["ranking/smallest_margin"], r["ranking/limiting"]
    (the feasible designs, best first by `objective`), r["runs/..."] for every design simulated,
    r["pruned"] (each pruned one and why)."""
    search = _lib().SizeOptions()
    search.motors = os.fspath(motors or "")
    search.gearboxes = os.fspath(gearboxes or "")
    search.ratios = [float(r) for r in (ratios or [])]
    search.objective = str(objective)
    search.top = int(top)
    search.prune = bool(prune)
    search.threads = int(jobs)
    arguments = []
    for k, values in (vary or {}).items():
        literals = [_toml_value(v) for v in values]
        if any("," in text for text in literals):
            raise StudyError(f"size: vary {_checked_key(k)}: a value holds a comma (it would split into extra points)")
        arguments.append(f"{_checked_key(k)}={','.join(literals)}")
    search.vary = arguments
    path = case
    if isinstance(case, Case):
        path, search.set = case.path, case._arguments()
    _lib().size(os.fspath(path), search, os.fspath(output), int(jobs), bool(resume), bool(wall_time))
    return read(output)


def read_catalog(path: str | os.PathLike[str] | None = None, kind: str = "motor") -> list[dict[str, Any]]:
    """A catalogue's entries of one kind ("motor" or "gearbox"; path None: the bundled one), each a
    dict: name, mass, price (None if not given), rotor_inertia (a gearbox's input inertia),
    ratios (gearboxes), keys (the case keys it sets, {key: value}) and line."""
    if kind not in ("motor", "gearbox"):
        raise InputError(f"read_catalog: kind {kind!r}: 'motor' or 'gearbox'")
    source, entries = _lib().read_catalog(os.fspath(path or ""), kind == "motor")
    return entries


# ----------------------------------------------------------------------------- reading files

def _text(value: Any) -> Any:
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "SOU":
            return [_text(v) for v in value]
        return value
    if isinstance(value, np.generic):
        return value.item()
    return value


def _read_group(h5: Any, group: Any) -> Result:
    import h5py
    datasets, columns, units, attrs = {}, {}, {}, {k: _text(v) for k, v in group.attrs.items()}
    group_attrs, nested = {}, {}

    def visit(name: str, obj: Any) -> None:
        if isinstance(obj, h5py.Dataset):
            value = obj[()]
            if value.dtype.names is None and value.dtype.kind in "SO":
                value = np.array([_text(v) for v in value.ravel()]).reshape(value.shape)
            datasets[name] = value
            columns[name] = [str(c) for c in _text(obj.attrs.get("columns", np.array([])))]
            units[name] = [str(u) for u in _text(obj.attrs.get("units", np.array([])))]
        elif isinstance(obj, h5py.Group) and obj.attrs:
            group_attrs[name] = {k: _text(v) for k, v in obj.attrs.items()}

    group.visititems(visit)
    # A killed run's file: `samples` says how many rows its last checkpoint made consistent; rows
    # past it may be half-written (docs/output-format.md).
    if attrs.get("status") == "incomplete" and "samples" in attrs and "time" in datasets:
        n, rows = int(attrs["samples"]), len(datasets["time"])
        if n < rows:
            for name, value in datasets.items():
                if name not in _EVENT_TABLES and value.ndim >= 1 and len(value) == rows:
                    datasets[name] = value[:n]
    # A drift file: one run per group with its own /time.
    for name, obj in group.items():
        if isinstance(obj, h5py.Group) and "time" in obj and "time" not in group:
            nested[name] = _read_group(h5, obj)
    return Result(datasets, columns, units, attrs, groups=nested, group_attrs=group_attrs)


def recover(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Bring a killed run's OUT.partial back to its last checkpoint (plays back OUT.partial.journal).

    Returns {"restored_blocks", "status", "samples", "t_end"}; raises when nothing can be recovered
    (a kill before the first checkpoint)."""
    return _lib().recover(os.fspath(path))


def read(path: str | os.PathLike[str]) -> Result:
    """Load any file the CLI writes (run, inverse, drift, compare --report .h5) into a Result."""
    import h5py
    path = os.fspath(path)
    journal = path + ".journal"
    if os.path.exists(journal) and os.path.getsize(journal) > 0:
        raise OutputError(f"'{path}' has an undo journal that is not empty (its writer was killed, or is still "
                          f"writing): deltasim.recover('{path}') (or `deltasim recover`) brings it back to its last "
                          f"checkpoint first")
    import stat
    try:
        mode = os.stat(path).st_mode
    except OSError as e:
        raise InputError(f"'{path}': cannot read it ({e.strerror})") from None
    if not stat.S_ISREG(mode):  # a FIFO or a device would block or never end
        raise InputError(f"'{path}' is not a regular file")
    try:
        with h5py.File(path, "r") as f:
            result = _read_group(f, f)
    except OSError as e:  # h5py's error for a file that is not HDF5 or is damaged
        raise InputError(f"'{path}': not a readable HDF5 file ({e})") from None
    except (KeyError, ValueError, TypeError) as e:
        raise InputError(f"'{path}': not a deltasim file, or a damaged one ({type(e).__name__}: {e})") from None
    result.path = path
    return result
