#!/usr/bin/python3
"""Run deltasim on a short case, plot it, and check every image exists and is not blank.

usage: test_plot_run.py DELTASIM_EXE SOURCE_DIR WORK_DIR
"""
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402

exe, source, work = sys.argv[1:4]
os.makedirs(work, exist_ok=True)
run = os.path.join(work, "run.h5")
subprocess.run([exe, "run", os.path.join(source, "cases", "report-pd.toml"), "-o", run, "--quiet",
                "--set", "simulation.duration=0.5"], check=True)
plots = os.path.join(work, "plots")
subprocess.run(["/usr/bin/python3", os.path.join(source, "postprocess", "plot_run.py"), run, "-o", plots], check=True)
expected = ["platform", "angles", "rates", "platform_velocity", "torques", "multipliers", "drift_position",
            "drift_velocity", "energy", "solver"]
failures = []
for name in expected:
    path = os.path.join(plots, name + ".png")
    if not os.path.exists(path):
        failures.append(f"{name}.png missing")
        continue
    img = mpimg.imread(path)
    if img.std() < 0.01:
        failures.append(f"{name}.png is blank")
# The default case with drives adds currents, voltages and the tracking error (with limit events).
drives = os.path.join(work, "drives.h5")
subprocess.run([exe, "run", os.path.join(source, "cases", "pick-and-place.toml"), "-o", drives, "--quiet",
                "--set", "drive.current_loop.current_limit=7"], check=True, stdout=subprocess.DEVNULL)
drive_plots = os.path.join(work, "drive_plots")
subprocess.run(["/usr/bin/python3", os.path.join(source, "postprocess", "plot_run.py"), drives, "-o", drive_plots],
               check=True, stdout=subprocess.DEVNULL)
for name in ("drive_current", "drive_voltage", "tracking"):
    path = os.path.join(drive_plots, name + ".png")
    if not os.path.exists(path) or mpimg.imread(path).std() < 0.01:
        failures.append(f"{name}.png missing or blank")
expected += ["drive_current", "drive_voltage", "tracking"]
drift = os.path.join(work, "drift.h5")
subprocess.run([exe, "drift", os.path.join(source, "cases", "report-pd.toml"), "-o", drift, "--duration", "0.3"],
               check=True, stdout=subprocess.DEVNULL)
subprocess.run(["/usr/bin/python3", os.path.join(source, "postprocess", "plot_drift.py"), drift, "-o", plots], check=True)
expected += ["drift_curves", "accuracy_cost"]
for name in expected[-2:]:
    path = os.path.join(plots, name + ".png")
    if not os.path.exists(path) or mpimg.imread(path).std() < 0.01:
        failures.append(f"{name}.png missing or blank")
# Comparison overlays against the bundled reference, and the animation.
reference = os.path.join(source, "tests", "reference", "report-pd-lumped-index1.h5")
full = os.path.join(work, "full.h5")
subprocess.run([exe, "run", os.path.join(source, "cases", "report-pd.toml"), "-o", full, "--quiet",
                "--set", "output.interval=0.01", "--set", "model.alpha=0.505"], check=True)
compare = subprocess.run(["/usr/bin/python3", os.path.join(source, "postprocess", "plot_compare.py"), full, reference,
                          "-o", plots, "--deltasim", exe, "--signals", "state/q"], stdout=subprocess.DEVNULL)
if compare.returncode != 1:
    failures.append(f"plot_compare.py should report the changed alpha as a failure, got exit {compare.returncode}")
gif = os.path.join(work, "robot.gif")
subprocess.run(["/usr/bin/python3", os.path.join(source, "postprocess", "animate.py"), run, "-o", gif, "--fps", "8"],
               check=True, stdout=subprocess.DEVNULL)
expected.append("compare_state_q")
for path in (os.path.join(plots, "compare_state_q.png"), gif):
    if not os.path.exists(path) or mpimg.imread(path).std() < 0.01:
        failures.append(f"{os.path.basename(path)} missing or blank")
if failures:
    sys.exit("; ".join(failures))
print(f"{len(expected)} plots present and not blank")
