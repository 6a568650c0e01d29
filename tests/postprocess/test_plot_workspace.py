#!/usr/bin/python3
"""Map a small workspace, plot it, and check every image exists and is not blank.

usage: test_plot_workspace.py DELTASIM_EXE SOURCE_DIR WORK_DIR
"""
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402

exe, source, work = sys.argv[1:4]
os.makedirs(work, exist_ok=True)
workspace = os.path.join(work, "workspace.h5")
subprocess.run([exe, "workspace", os.path.join(source, "cases", "pick-and-place.toml"), "-o", workspace,
                "--resolution", "15"], check=True, stdout=subprocess.DEVNULL)
plots = os.path.join(work, "plots")
subprocess.run(["/usr/bin/python3", os.path.join(source, "postprocess", "plot_workspace.py"), workspace, "-o", plots],
               check=True, stdout=subprocess.DEVNULL)
expected = ["xy_condition", "xz_condition", "xy_singularity", "xz_singularity"]
failures = []
for name in expected:
    path = os.path.join(plots, name + ".png")
    if not os.path.exists(path):
        failures.append(f"{name}.png missing")
    elif mpimg.imread(path).std() < 0.01:
        failures.append(f"{name}.png is blank")
# A file that is not a workspace map is refused with a message, not a traceback.
run = os.path.join(work, "run.h5")
subprocess.run([exe, "run", os.path.join(source, "cases", "report-pd.toml"), "-o", run, "--quiet",
                "--set", "simulation.duration=0.01"], check=True, stdout=subprocess.DEVNULL)
wrong = subprocess.run(["/usr/bin/python3", os.path.join(source, "postprocess", "plot_workspace.py"), run, "-o", plots],
                       capture_output=True, text=True)
if wrong.returncode == 0 or "not a workspace file" not in wrong.stderr:
    failures.append(f"a run file should be refused, got exit {wrong.returncode}: {wrong.stderr.strip()}")
if failures:
    sys.exit("; ".join(failures))
print(f"{len(expected)} workspace plots present and not blank")
