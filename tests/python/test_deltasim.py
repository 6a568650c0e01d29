"""The Python module against the CLI: same numbers to the bit, same files byte for byte, same
errors; and reading every kind of file the CLI writes. Run by CTest with
PYTHONPATH=build/python and /usr/bin/python3 -m pytest; DELTASIM_EXE and DELTASIM_SOURCE_DIR
name the executable and the repository."""
import os
import subprocess
import threading

import numpy as np
import pytest

import deltasim

SOURCE = os.environ["DELTASIM_SOURCE_DIR"]
EXE = os.environ["DELTASIM_EXE"]
REPORT_PD = os.path.join(SOURCE, "cases", "report-pd.toml")


def cli(*args):
    return subprocess.run([EXE, *args], capture_output=True, text=True)


def test_a_forearm_loop_in_one_process_equals_the_cli_to_the_bit(tmp_path):
    base = deltasim.load_case(REPORT_PD, set={"simulation.duration": 0.5})
    for k, length in enumerate(np.linspace(0.55, 0.75, 10)):
        case = base.with_values({"robot.forearm_length": float(length)})
        r = deltasim.run(case)
        assert r.complete, r.summary["failure"]
        out = tmp_path / f"cli-{k}.h5"
        p = cli("run", REPORT_PD, "-q", "-o", str(out), "--set", "simulation.duration=0.5",
                "--set", f"robot.forearm_length={float(length)!r}")
        assert p.returncode == 0, p.stderr
        f = deltasim.read(out)
        assert set(r.datasets) == set(f.datasets) - {"drive/events"}
        for name in r.datasets:
            assert np.array_equal(r[name], f[name]), name
        assert r.summary["steps"] == f.summary["steps"]
        mine = tmp_path / f"py-{k}.h5"
        r.to_hdf5(mine)
        assert mine.read_bytes() == out.read_bytes(), "to_hdf5 is not the CLI's file"


def test_case_keys_read_and_change_and_bad_values_raise_case_error():
    case = deltasim.load_case(REPORT_PD, set={"solver.rtol": 1e-6})
    assert case["robot.forearm_length"] == 0.6
    assert case["solver.rtol"] == 1e-6
    assert case["initial.phi"] == [0.5, 0.5, 0.5]
    with pytest.raises(KeyError, match="not set"):
        case["solver.max_order"]
    case["robot.forearm_length"] = 0.65
    assert case["robot.forearm_length"] == 0.65
    with pytest.raises(deltasim.CaseError, match=r"robot\.gravity: must be in \[0, 100\]"):
        case["robot.gravity"] = 1e308
    assert case["robot.forearm_length"] == 0.65  # a rejected change leaves the case as it was
    with pytest.raises(deltasim.CaseError, match="did you mean"):
        deltasim.load_case(REPORT_PD, set={"solver.rtoll": 1e-6})
    with pytest.raises(deltasim.Error):
        deltasim.load_case(os.path.join(SOURCE, "cases"))


def test_one_chains_element_is_a_key_and_runs_as_the_cli_runs_it(tmp_path):
    case = deltasim.load_case(REPORT_PD, set={"robot.forearm_length[2]": 0.61, "simulation.duration": 0.1})
    assert case["robot.forearm_length[2]"] == 0.61
    assert case["robot.forearm_length[0]"] == 0.6  # the file's single number, for every chain
    r = deltasim.run(case)
    out = tmp_path / "cli.h5"
    subprocess.run([EXE, "run", REPORT_PD, "-o", str(out), "--set", "robot.forearm_length[2]=0.61",
                    "--set", "simulation.duration=0.1"], check=True, capture_output=True)
    cli = deltasim.read(str(out))
    assert np.array_equal(r["state/q"], cli["state/q"])
    assert list(cli.attrs["forearm_length"]) == [0.6, 0.6, 0.61]
    with pytest.raises(deltasim.CaseError, match="is not a case key"):
        deltasim.load_case(REPORT_PD, set={"robot.forearm_length[3]": 0.6})
    # As on the command line, a whole key set after an element replaces it.
    case["robot.forearm_length"] = 0.65
    assert case["robot.forearm_length[2]"] == 0.65
    assert "robot.forearm_length[2]" not in case.overrides


def test_case_warnings_and_the_settled_tracking_error_are_the_clis(tmp_path):
    quintic = os.path.join(SOURCE, "cases", "report-quintic.toml")
    warnings = deltasim.load_case(quintic).warnings
    assert len(warnings) == 1 and "does not follow it" in warnings[0]
    p = cli("run", quintic, "-q", "-o", str(tmp_path / "quintic.h5"))
    assert p.stderr == "deltasim: warning: " + warnings[0] + "\n"
    assert deltasim.load_case(REPORT_PD).warnings == []
    r = deltasim.run(deltasim.load_case(REPORT_PD, set={"simulation.duration": 0.5}))
    assert 0 < r.summary["max_settled_tracking_error"] < r.summary["max_tracking_error"]


def test_threads_run_cases_at_once_with_the_results_of_one_at_a_time():
    case = deltasim.load_case(os.path.join(SOURCE, "cases", "pick-and-place.toml"), set={"simulation.duration": 0.3})
    alone = deltasim.run(case)
    results = [None, None]

    def work(i):
        results[i] = deltasim.run(case)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        for name in alone.datasets:
            assert np.array_equal(r[name], alone[name]), name


def test_a_failed_run_is_a_result_that_says_why():
    r = deltasim.run(deltasim.load_case(REPORT_PD, set={"solver.max_steps": 50}))
    assert not r.complete
    assert "max_steps" in r.summary["failure"]
    assert len(r.time) > 0


def test_output_errors_are_output_errors(tmp_path):
    r = deltasim.run(deltasim.load_case(REPORT_PD, set={"simulation.duration": 0.05}))
    with pytest.raises(deltasim.OutputError, match="cannot create the output file"):
        r.to_hdf5("/nonexistent-dir/x.h5")
    with pytest.raises(deltasim.OutputError, match="is the input"):
        deltasim.inverse(deltasim.load_case(os.path.join(SOURCE, "cases", "report-quintic.toml")),
                         path=os.path.join(SOURCE, "cases", "report-quintic.toml"))


def test_inverse_drift_and_compare_as_in_the_cli(tmp_path):
    inv = deltasim.inverse(deltasim.load_case(os.path.join(SOURCE, "cases", "report-quintic.toml")))
    assert inv["state/a"].shape[1] == 6
    assert inv.columns("state/a")[3] == "phi1"
    assert inv.complete

    d = deltasim.drift(deltasim.load_case(REPORT_PD, set={"simulation.duration": 0.2}), ["index1", "ggl"])
    assert set(d.groups) == {"minimal", "index1", "ggl"}
    assert d.group("ggl").time.shape == (201,)
    assert d.group("index1").column("diagnostics/energy", "T + V - W").shape == (201,)
    assert len(d["drift_table"]) == 3

    ref = tmp_path / "ref.h5"
    assert cli("run", REPORT_PD, "-q", "-o", str(ref), "--set", "simulation.duration=0.2").returncode == 0
    same = deltasim.run(deltasim.load_case(REPORT_PD, set={"simulation.duration": 0.2}))
    same.to_hdf5(tmp_path / "same.h5")
    assert deltasim.compare(tmp_path / "same.h5", ref)
    other = deltasim.run(deltasim.load_case(REPORT_PD, set={"simulation.duration": 0.2, "model.alpha": 0.3}))
    other.to_hdf5(tmp_path / "other.h5")
    report = tmp_path / "report.h5"
    outcome = deltasim.compare(tmp_path / "other.h5", ref, report=report)
    assert not outcome and outcome.failed
    read = deltasim.read(report)
    assert read.attrs["program"] == "deltasim compare" and read.attrs["status"] == "complete"
    assert read.attrs["pass"] == 0
    failed = outcome.failed[0].replace("/", ".")
    assert f"{failed}/violation" in read.datasets and read.group_attrs[failed]["pass"] == 0
    assert read.units(f"{failed}/time") == ["s"]
    # Written as every output is: PATH.partial renamed over PATH, nothing left beside it.
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith("report")) == ["report.h5"]
    csv = tmp_path / "report.csv"
    deltasim.compare(tmp_path / "other.h5", ref, report=csv)
    assert csv.read_text().startswith("signal,time,reference,actual,low,high,violation\n")
    assert not (tmp_path / "report.csv.partial").exists()
    with pytest.raises(deltasim.OutputError):
        deltasim.compare(tmp_path / "other.h5", ref, report=ref)  # never over a compared file
    with pytest.raises(deltasim.CompareError, match="--time"):
        deltasim.compare(tmp_path / "same.h5", ref, time=float("inf"))


def test_read_gives_one_dimensional_datasets_and_their_columns(tmp_path):
    out = tmp_path / "pp.h5"
    assert cli("run", os.path.join(SOURCE, "cases", "pick-and-place.toml"), "-q", "-o", str(out),
               "--set", "simulation.duration=0.2").returncode == 0
    r = deltasim.read(out)
    assert r["diagnostics/energy"].ndim == 1
    assert r.column("diagnostics/energy", "T + V - W") is r["diagnostics/energy"]
    assert r.column("drive/current", "i2").shape == r.time.shape
    assert r.units("drive/voltage") == ["V", "V", "V"]
    assert r.summary["steps"] > 0 and r.complete


def test_per_arm_drive_data_round_trips_as_one_number_or_three(tmp_path):
    pp = os.path.join(SOURCE, "cases", "pick-and-place.toml")
    case = deltasim.load_case(pp, set={"simulation.duration": 0.2, "drive.gearbox.ratio": [50, 60, 50]})
    assert case["drive.gearbox.ratio"] == [50, 60, 50]
    r = deltasim.run(case)
    assert r.complete, r.summary["failure"]
    mine = tmp_path / "py.h5"
    r.to_hdf5(mine)
    out = tmp_path / "cli.h5"
    p = cli("run", pp, "-q", "-o", str(out), "--set", "simulation.duration=0.2", "--set", "drive.gearbox.ratio=[50, 60, 50]")
    assert p.returncode == 0, p.stderr
    assert mine.read_bytes() == out.read_bytes()
    f = deltasim.read(out)
    drive = f.group_attrs["drive"]
    assert list(drive["gearbox.ratio"]) == [50.0, 60.0, 50.0]  # the arms differ: three numbers
    assert drive["motor.resistance"] == 0.35                    # alike: one
    assert list(f.drive_data("gearbox.ratio")) == [50.0, 60.0, 50.0]
    assert list(f.drive_data("motor.resistance")) == [0.35] * 3
    # Arm 2's gear changes arm 2's current; the others barely move.
    alike = deltasim.run(deltasim.load_case(pp, set={"simulation.duration": 0.2}))
    change = np.abs(r["drive/current"] - alike["drive/current"]).max(axis=0)
    assert change[1] > 10 * max(change[0], change[2])
    with pytest.raises(deltasim.CaseError, match=r"drive\.gearbox\.ratio: expected a number or an array of 3 numbers"):
        case["drive.gearbox.ratio"] = [50, 60]


def test_a_sweep_from_python_gives_the_study_file(tmp_path):
    out = tmp_path / "study.h5"
    s = deltasim.sweep(case=REPORT_PD, vary={"model.alpha": [0.3, 0.5], "simulation.duration": [0.1]}, output=out, jobs=2)
    assert s["done"] == 2 and s["complete"] and s["failed"] == 0
    r = deltasim.read(out)
    assert r["runs/max_abs_tau"].shape == (2, 3)
    assert list(r["runs/parameters/model.alpha"]) == [0.3, 0.5]
    alone = deltasim.run(deltasim.load_case(REPORT_PD, set={"model.alpha": 0.5, "simulation.duration": 0.1}))
    assert np.array_equal(r["runs/max_abs_tau"][1], np.abs(alone["input/tau"]).max(axis=0))
    with pytest.raises(deltasim.StudyError):
        deltasim.sweep(case=REPORT_PD, vary={}, output=out)


def test_the_workspace_from_python_is_the_cli_map(tmp_path):
    case = deltasim.load_case(os.path.join(SOURCE, "cases", "pick-and-place.toml"))
    w = deltasim.workspace(case, resolution=9)
    assert w["x"].shape == w["y"].shape == w["z"].shape == (9,)
    assert w["reachable"].shape == (9, 9, 9) and w["reachable"].dtype == np.uint8
    assert w["holding_torque"].shape == (9, 9, 9, 3)
    reachable = w["reachable"] == 1
    assert reachable.any() and not reachable.all()
    assert np.isnan(w["condition_number"][~reachable]).all()
    assert (w["condition_number"][reachable] >= 1).all()
    assert w.attrs["reachable_fraction"] == pytest.approx(reachable.mean())
    assert w.units("holding_torque") == ["N m"] * 3
    out = tmp_path / "cli.h5"
    p = cli("workspace", case.path, "--resolution", "9", "-o", str(out))
    assert p.returncode == 0, p.stderr
    f = deltasim.read(out)
    for name in w.datasets:
        assert np.array_equal(w[name], f[name], equal_nan=True), name
    assert deltasim.workspace(case.path, resolution=9, output=tmp_path / "py.h5").attrs["resolution"] == 9
    with pytest.raises(deltasim.InputError, match="resolution must be between 2"):
        deltasim.workspace(case, resolution=1)


def test_summary_json_holds_every_figure_of_the_run_inverse_info_and_drift(tmp_path):
    import json
    pp = os.path.join(SOURCE, "cases", "pick-and-place.toml")
    out, js = tmp_path / "pp.h5", tmp_path / "pp.json"
    p = cli("run", pp, "-q", "-o", str(out), "--summary-json", str(js))
    assert p.returncode == 0, p.stderr
    s = json.loads(js.read_text())
    f = deltasim.read(out)
    diag = f.group_attrs["diagnostics"]
    assert s["run"]["solver"]["steps"] == f.summary["steps"]
    assert s["run"]["max_abs_energy_error"] == diag["max_abs_energy_error"]
    assert s["run"]["rms_torque"] == list(diag["rms_torque"])
    assert s["run"]["max_settled_tracking_error"] == diag["max_settled_tracking_error"]
    assert s["drive"]["gear_loss"] == diag["gear_loss"]
    assert s["drive"]["regenerated_energy"] == diag["regenerated_energy"]
    # The run's own motor side, envelope margins and verdict: in the file, the JSON and Python alike.
    assert s["drive"]["peak_shaft_torque"] == list(diag["peak_shaft_torque"])
    assert 1.8 < min(s["drive"]["peak_torque_margin"]) < 1.9
    assert s["drive"]["feasible"] is True and f.attrs["feasible"] == 1 and f.attrs["limiting"] == s["drive"]["limiting"]
    r = deltasim.run(deltasim.load_case(pp))
    assert r.summary["feasible"] and r.summary["limiting"] == s["drive"]["limiting"]
    assert r.summary["rms_shaft_torque"] == s["drive"]["rms_shaft_torque"]
    for command, extra in (("inverse", ["-o", str(tmp_path / "id.h5")]), ("info", []),
                           ("drift", ["-o", str(tmp_path / "drift.h5"), "--duration", "0.1"])):
        path = tmp_path / f"{command}.json"
        p = cli(command, pp, *extra, "--summary-json", str(path))
        assert p.returncode == 0, p.stderr
        s = json.loads(path.read_text())
        assert s["command"] == command and s["case"] == "pick-and-place"
    assert len(json.loads((tmp_path / "drift.json").read_text())["formulations"]) >= 3
    assert json.loads((tmp_path / "inverse.json").read_text())["inverse"]["rms_current"][0] > 0


def test_sampled_control_runs_on_arkode_by_default_and_equals_the_cli_to_the_bit(tmp_path):
    # solver.integrator = auto takes ARKODE for a sampled controller; the file says which ran.
    sampled = {"input.sample_rate": 1000, "simulation.duration": 0.3}
    r = deltasim.run(deltasim.load_case(REPORT_PD, set=sampled))
    assert r.complete, r.summary["failure"]
    assert r.summary["steps"] <= 2 * 300  # one or two steps per 1 ms sample (more in the start transient)
    mine = tmp_path / "py.h5"
    r.to_hdf5(mine)
    a = deltasim.read(mine).attrs
    assert a["integrator"] == "arkode" and a["formulation"] == "minimal" and a["arkode_order"] == 3
    ida = deltasim.run(deltasim.load_case(REPORT_PD, set=dict(sampled, **{"solver.integrator": "ida"})))
    assert ida.summary["steps"] > 3 * 300
    out = tmp_path / "cli.h5"
    p = cli("run", REPORT_PD, "-q", "-o", str(out), "--set", "input.sample_rate=1000", "--set", "simulation.duration=0.3")
    assert p.returncode == 0, p.stderr
    assert mine.read_bytes() == out.read_bytes()


def test_a_killed_run_is_recovered_and_read_refuses_a_file_left_mid_checkpoint(tmp_path):
    import signal
    import time
    out = tmp_path / "run.h5"
    partial = str(out) + ".partial"
    p = subprocess.Popen([EXE, "run", os.path.join(SOURCE, "cases", "report-coast-long.toml"), "-q", "-o", str(out),
                          "--set", "simulation.duration=1e5", "--set", "output.interval=1e-3"])
    time.sleep(1.5)
    p.send_signal(signal.SIGKILL)
    p.wait()
    recovered = deltasim.recover(partial)
    assert recovered["status"] == "incomplete"
    assert recovered["samples"] >= 1024
    r = deltasim.read(partial)
    assert len(r.time) == recovered["samples"]
    assert r.time[-1] == recovered["t_end"]
    # A journal left beside the file (the writer was killed inside a checkpoint): read refuses
    # until recover has played it back (this one holds no whole record: nothing to restore).
    with open(partial + ".journal", "wb") as j:
        j.write(b"\x01" * 40)
    with pytest.raises(deltasim.OutputError, match="recover"):
        deltasim.read(partial)
    assert deltasim.recover(partial)["restored_blocks"] == 0
    assert not os.path.exists(partial + ".journal")
    assert len(deltasim.read(partial).time) == recovered["samples"]


def test_a_set_key_is_a_key_and_a_huge_integer_meets_the_keys_range():
    # Text after a key would set another value than the one asked for (issue 22).
    with pytest.raises(deltasim.CaseError, match="is not a case key"):
        deltasim.load_case(REPORT_PD, set={"model.alpha=0.9 #": 0.5})
    with pytest.raises(deltasim.CaseError, match="must be in"):
        deltasim.load_case(REPORT_PD, set={"model.alpha": 2 ** 63 - 1})


def test_read_raises_deltasim_errors_for_what_is_not_a_deltasim_file(tmp_path):
    text = tmp_path / "not.h5"
    text.write_text("not HDF5")
    with pytest.raises(deltasim.InputError, match="not a readable HDF5 file"):
        deltasim.read(text)
    with pytest.raises(deltasim.InputError, match="cannot read it"):
        deltasim.read(tmp_path / "missing.h5")
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(deltasim.InputError, match="not a regular file"):
        deltasim.read(fifo)  # refused without blocking


def test_sweep_refuses_what_it_would_misread(tmp_path):
    # A study file with case= or vary= (the CLI refuses it), and values whose text holds a comma.
    with pytest.raises(deltasim.StudyError, match="not both"):
        deltasim.sweep(os.path.join(SOURCE, "cases", "studies", "forearm-gear.toml"), case=REPORT_PD,
                       vary={"model.alpha": [0.3]}, output=tmp_path / "s.h5")
    with pytest.raises(deltasim.StudyError, match="holds a comma"):
        deltasim.sweep(case=REPORT_PD, vary={"initial.phi": [[0.1, 0.2, 0.3]]}, output=tmp_path / "s.h5")
    with pytest.raises(deltasim.CaseError, match="is not a case key"):
        deltasim.sweep(case=REPORT_PD, vary={"model.alpha=0.9 #": [0.3]}, output=tmp_path / "s.h5")


def test_a_payload_picked_and_placed_from_python_is_the_clis_run(tmp_path):
    pp = os.path.join(SOURCE, "cases", "pick-and-place.toml")
    keys = {"robot.payload_mass": 0.5, "trajectory.carry_payload": True, "trajectory.dwell_pick": 0.1,
            "trajectory.dwell_place": 0.1, "trajectory.cycle_time": 0.8, "simulation.duration": 1.6}
    r = deltasim.run(deltasim.load_case(pp).with_values(keys))
    assert r.complete, r.summary["failure"]
    events = r["payload/events"]
    assert events.shape == (4, 4)
    assert list(events[:, 1]) == [1, 0, 1, 0]
    assert list(events[:, 2]) == [1.0, 0.5, 1.0, 0.5]
    out = tmp_path / "cli.h5"
    sets = [a for k, v in keys.items() for a in ("--set", f"{k}={'true' if v is True else repr(v)}")]
    p = cli("run", pp, "-q", "-o", str(out), *sets)
    assert p.returncode == 0, p.stderr
    f = deltasim.read(out)
    assert np.array_equal(f["payload/events"], events)
    assert np.array_equal(f["state/q"], r["state/q"])
    inv = deltasim.inverse(deltasim.load_case(pp).with_values(keys))
    assert np.array_equal(inv["payload/events"][:, 0], events[:, 0])


def test_size_from_python_ranks_as_the_cli_does_and_catalogues_read(tmp_path):
    pp = os.path.join(SOURCE, "cases", "pick-and-place.toml")
    r = deltasim.size(deltasim.load_case(pp), output=tmp_path / "py.h5", ratios=[25, 40], wall_time=False)
    p = cli("size", pp, "-q", "--ratios", "25,40", "--no-wall-time", "-o", str(tmp_path / "cli.h5"))
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "py.h5").read_bytes() == (tmp_path / "cli.h5").read_bytes()
    best = r["ranking/motor"][0], r["ranking/gearbox"][0], r["ranking/ratio"][0]
    assert f"1. {best[0]} + {best[1]} {best[2]:g}:1" in p.stdout
    assert np.all(np.diff(r["ranking/objective"]) >= 0)  # best (lightest) first
    assert r.attrs["candidates"] == 5 * 4 * 2 and r.attrs["pruned_designs"] == len(r["pruned"])
    motors = deltasim.read_catalog(kind="motor")
    assert [m["name"] for m in motors] == ["LV100", "LV200", "LV400", "LV750", "LV1000"]
    assert motors[2]["keys"]["drive.motor.torque_constant"] == 0.085
    gears = deltasim.read_catalog(kind="gearbox")
    assert gears[1]["ratios"][0] == 5 and gears[1]["keys"]["drive.gearbox.rated_torque"] == 40
    with pytest.raises(deltasim.InputError, match="no gearbox .* offers it"):
        deltasim.size(pp, output=tmp_path / "bad.h5", ratios=[7])


def test_the_package_says_its_version_reprs_and_types_as_documented(tmp_path):
    cli_version = cli("--version").stdout
    assert deltasim.__version__ and deltasim.__version__ in cli_version
    # The source tree's copy (the plot scripts' import, no compiled module) reads the same version.
    p = subprocess.run(["/usr/bin/python3", "-c", "import deltasim; print(deltasim.__version__)"], capture_output=True,
                       text=True, env={**os.environ, "PYTHONPATH": os.path.join(SOURCE, "python")})
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == deltasim.__version__

    case = deltasim.load_case(REPORT_PD, set={"simulation.duration": 0.1})
    assert repr(case) == f"deltasim.Case({REPORT_PD!r}, {{'simulation.duration': 0.1}})"
    with pytest.raises(AttributeError):
        case.path = "elsewhere.toml"  # the path is fixed; keys change through case[key] = value
    r = deltasim.run(case)
    assert repr(r).startswith("<deltasim.Result in memory; complete;")
    assert f"{len(r.time)} samples" in repr(r)
    out = tmp_path / "run.h5"
    r.to_hdf5(out)
    read = deltasim.read(out)
    assert repr(read).startswith(f"<deltasim.Result {str(out)!r}; complete;")

    import inspect
    package_dir = os.path.dirname(deltasim.__file__)
    assert os.path.exists(os.path.join(package_dir, "py.typed"))
    for name in deltasim.__all__:
        thing = getattr(deltasim, name)
        if inspect.isfunction(thing):
            signature = inspect.signature(thing)
            assert signature.return_annotation is not inspect.Signature.empty, name
            for parameter in signature.parameters.values():
                assert parameter.annotation is not inspect.Parameter.empty, f"{name}({parameter.name})"


def test_docs_python_md_names_every_public_name():
    with open(os.path.join(SOURCE, "docs", "python.md"), encoding="utf-8") as f:
        docs = f.read()
    missing = [name for name in deltasim.__all__ if name not in docs]
    assert not missing, f"docs/python.md does not mention {missing}"


def test_a_solver_workspace_carries_ida_from_run_to_run_with_the_numbers_of_a_fresh_start():
    base = deltasim.load_case(REPORT_PD, set={"simulation.duration": 0.3})
    ws = deltasim.SolverWorkspace()
    fresh = [deltasim.run(base.with_values({"model.alpha": a})) for a in (0.3, 0.5)]
    kept = [deltasim.run(base.with_values({"model.alpha": a}), workspace=ws) for a in (0.3, 0.5)]
    assert ws.reuses == 1 and "reuses=1" in repr(ws)
    for a, b in zip(fresh, kept):
        for name in a.datasets:
            assert np.array_equal(a[name], b[name]), name
    ws.release()
    deltasim.run(base, workspace=ws)
    assert ws.reuses == 1, "a released workspace starts fresh"


def test_a_runs_printout_is_the_clis(tmp_path):
    case = deltasim.load_case(os.path.join(SOURCE, "cases", "pick-and-place.toml"))
    r = deltasim.run(case)
    p = cli("run", os.path.join(SOURCE, "cases", "pick-and-place.toml"), "-q", "-o", str(tmp_path / "pp.h5"))
    assert p.returncode == 0, p.stderr
    printed = p.stdout.splitlines()[1:]
    # The wall time differs from run to run; every other figure is the CLI's to the digit.
    strip = lambda lines: [line.split(", wall ")[0] for line in lines]  # noqa: E731
    assert strip(r.printout) == strip(printed)
    assert any(line.startswith("  motor shafts: peak torque") for line in r.printout)
    with pytest.raises(deltasim.Error):
        deltasim.read(tmp_path / "pp.h5").printout
