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
import numpy as np  # noqa: E402
from PIL import Image  # matplotlib's own dependency: it reads the GIF  # noqa: E402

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
for name in ("drive_current", "drive_voltage", "drive_shaft_torque", "drive_shaft_speed", "torque_speed", "tracking"):
    path = os.path.join(drive_plots, name + ".png")
    if not os.path.exists(path) or mpimg.imread(path).std() < 0.01:
        failures.append(f"{name}.png missing or blank")
expected += ["drive_current", "drive_voltage", "drive_shaft_torque", "drive_shaft_speed", "torque_speed", "tracking"]
# The 3D path of the planar pick-and-place (Yp is round-off): the same scale on every axis (box
# aspect proportional to the axis spans) and the flat Y axis not shrunk to the round-off.
sys.path.insert(0, os.path.join(source, "postprocess"))
import plot_run  # noqa: E402

ax3 = plot_run.path_figure(plot_run.deltasim.read(drives), os.path.join(work, "path_check.png"))
spans = np.array([np.ptp(ax3.get_xlim3d()), np.ptp(ax3.get_ylim3d()), np.ptp(ax3.get_zlim3d())])
aspect = np.asarray(ax3.get_box_aspect())
if not np.allclose(aspect / aspect[0], spans / spans[0], rtol=1e-6):
    failures.append(f"platform path: box aspect {aspect} is not proportional to the axis spans {spans}")
if spans[1] < 0.1 * spans[0]:
    failures.append(f"platform path: the flat Y axis spans only {spans[1]:.3g} mm of {spans[0]:.3g} mm")
# The torque-speed plane: the operating points are the file's (Kt i, N phi'), the star its RMS point,
# and the regions the motor's rated and peak torque.
import plot_torque_speed  # noqa: E402

drive_run = plot_run.deltasim.read(drives)
axes = plot_torque_speed.torque_speed_figure(drive_run, os.path.join(work, "ts_check.png"))
kt = drive_run.drive_data("motor.torque_constant")
for m, ax in enumerate(axes):
    points = [ln for ln in ax.get_lines() if ln.get_label() == "operating points"][0]
    star = [ln for ln in ax.get_lines() if ln.get_label() == "RMS point"][0]
    tau = kt[m] * drive_run["drive/current"][:, m]
    if not np.allclose(points.get_ydata(), tau, rtol=1e-12, atol=0):
        failures.append(f"torque_speed: motor {m + 1}'s points are not Kt i")
    if not np.isclose(star.get_ydata()[0], np.sqrt(np.mean(tau ** 2)), rtol=1e-12):
        failures.append(f"torque_speed: motor {m + 1}'s RMS point is not the RMS of Kt i")
if plot_torque_speed.main([run, "-o", os.path.join(work, "ts-none")]) != 2:
    failures.append("plot_torque_speed.py on a run without drives should exit 2")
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
# Signals as deltasim compare takes them (commas, one column), the executable from DELTASIM_EXE.
both = os.path.join(work, "compare-both")
compare = subprocess.run(["/usr/bin/python3", os.path.join(source, "postprocess", "plot_compare.py"), full, reference,
                          "-o", both, "--signals", "state/q,input/tau:tau1"], capture_output=True, text=True,
                         env={**os.environ, "DELTASIM_EXE": exe, "PATH": "/usr/bin:/bin"})
for name in ("compare_state_q.png", "compare_input_tau.png"):
    if compare.returncode != 1 or not os.path.exists(os.path.join(both, name)):
        failures.append(f"plot_compare.py --signals state/q,input/tau:tau1 made no {name} (exit {compare.returncode}): "
                        f"{compare.stdout} {compare.stderr}")
none = subprocess.run(["/usr/bin/python3", os.path.join(source, "postprocess", "plot_compare.py"), full, reference,
                       "-o", both, "--deltasim", exe, "--signals", "state/nothing"], capture_output=True, text=True)
if none.returncode != 2 or "no plots written" not in none.stderr:
    failures.append(f"plot_compare.py on a signal not compared should say no plots were written and exit 2, got "
                    f"{none.returncode}: {none.stdout} {none.stderr}")
gif = os.path.join(work, "robot.gif")
# few frames to stay fast: --min-frames lifts the 0.5 s at 8 fps (5 frames) to 12
subprocess.run(["/usr/bin/python3", os.path.join(source, "postprocess", "animate.py"), run, "-o", gif, "--fps", "8",
                "--min-frames", "12", "--dpi", "50"], check=True, stdout=subprocess.DEVNULL)
with Image.open(gif) as image:
    if image.n_frames != 12:
        failures.append(f"robot.gif has {image.n_frames} frames, not the 12 asked for")
expected.append("compare_state_q")
for path in (os.path.join(plots, "compare_state_q.png"), gif):
    if not os.path.exists(path) or mpimg.imread(path).std() < 0.01:
        failures.append(f"{os.path.basename(path)} missing or blank")
# A 2-D grid study with a failing point: heat maps and 1-D plots; a random study: a scatter matrix.
grid = os.path.join(work, "grid.h5")
subprocess.run([exe, "sweep", "--case", os.path.join(source, "cases", "report-pd.toml"), "-o", grid, "-q",
                "--vary", "model.alpha=0.3,0.5", "--vary", "solver.max_steps=30,100000",
                "--vary", "simulation.duration=0.3"], stdout=subprocess.DEVNULL)  # exit 1: a point fails
sweep_plots = os.path.join(work, "sweep-plots")
subprocess.run(["/usr/bin/python3", os.path.join(source, "postprocess", "plot_sweep.py"), grid, "-o", sweep_plots],
               check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
random_study = os.path.join(work, "random.toml")
with open(random_study, "w") as f:
    f.write(f'case = "{os.path.join(source, "cases", "report-pd.toml")}"\n[set]\nsimulation.duration = 0.3\n'
            '[random]\nmethod = "latin_hypercube"\nsamples = 8\nseed = 3\n'
            '[[random.parameter]]\nkey = "robot.platform_mass"\nlow = 0.45\nhigh = 0.55\n'
            '[[random.parameter]]\nkey = "model.alpha"\nlow = 0.3\nhigh = 0.6\n')
random_h5 = os.path.join(work, "random.h5")
subprocess.run([exe, "sweep", random_study, "-o", random_h5, "-q"], check=True, stdout=subprocess.DEVNULL)
subprocess.run(["/usr/bin/python3", os.path.join(source, "postprocess", "plot_sweep.py"), random_h5, "-o", sweep_plots],
               check=True, stdout=subprocess.DEVNULL)
# A named zip group: cases/studies/motors.toml (one series per motor against the cycle time), and
# the same motors alone (against the labels).
motors_h5 = os.path.join(work, "motors.h5")
subprocess.run([exe, "sweep", os.path.join(source, "cases", "studies", "motors.toml"), "-o", motors_h5, "-q"], check=True,
               stdout=subprocess.DEVNULL)
subprocess.run(["/usr/bin/python3", os.path.join(source, "postprocess", "plot_sweep.py"), motors_h5, "-o", sweep_plots],
               check=True, stdout=subprocess.DEVNULL)
with open(os.path.join(source, "cases", "studies", "motors.toml")) as f:
    motors_only = f.read().replace('[[grid]]\nkey = "trajectory.cycle_time"\nvalues = [0.45, 0.6, 0.8, 1.0]\n', "")
motors_only = motors_only.replace('case = "../pick-and-place.toml"', f'case = "{os.path.join(source, "cases", "pick-and-place.toml")}"')
if "[[grid]]" in motors_only:
    failures.append("the motors study's grid was not removed for the labels-only study")
with open(os.path.join(work, "motors-only.toml"), "w") as f:
    f.write(motors_only)
subprocess.run([exe, "sweep", os.path.join(work, "motors-only.toml"), "-o", os.path.join(work, "motors-only.h5"), "-q"],
               check=True, stdout=subprocess.DEVNULL)
subprocess.run(["/usr/bin/python3", os.path.join(source, "postprocess", "plot_sweep.py"), os.path.join(work, "motors-only.h5"),
                "-o", sweep_plots], check=True, stdout=subprocess.DEVNULL)
# A sizing search: the region per motor, the Pareto front and the best design's torque-speed plane.
size_h5 = os.path.join(work, "size.h5")
subprocess.run([exe, "size", os.path.join(source, "cases", "pick-and-place.toml"), "--ratios", "25,40", "-o", size_h5, "-q"],
               check=True, stdout=subprocess.DEVNULL)
subprocess.run(["/usr/bin/python3", os.path.join(source, "postprocess", "plot_size.py"), size_h5, "-o", sweep_plots,
                "--deltasim", exe], check=True, stdout=subprocess.DEVNULL)
for name in ("map_max_abs_tau", "vs_model_alpha", "vs_solver_max_steps", "scatter_matrix", "vs_robot_platform_mass",
             "vs_trajectory_cycle_time", "vs_motor", "size_region", "size_pareto", "size_best_torque_speed"):
    expected.append(name)
    path = os.path.join(sweep_plots, name + ".png")
    if not os.path.exists(path) or mpimg.imread(path).std() < 0.01:
        failures.append(f"{name}.png (plot_sweep.py) missing or blank")
# Another mechanical system (Andrews' squeezer): its run, its drift study and a sweep over it.
andrews = os.path.join(source, "cases", "andrews.toml")
system_plots = os.path.join(work, "system_plots")
for command, script, name in (("run", "plot_run.py", "andrews-run.h5"), ("drift", "plot_drift.py", "andrews-drift.h5")):
    subprocess.run([exe, command, andrews, "-o", os.path.join(work, name)], check=True, stdout=subprocess.DEVNULL)
    subprocess.run(["/usr/bin/python3", os.path.join(source, "postprocess", script), os.path.join(work, name), "-o",
                    system_plots], check=True, stdout=subprocess.DEVNULL)
subprocess.run([exe, "sweep", "--case", andrews, "-o", os.path.join(work, "andrews-sweep.h5"), "-q", "--vary",
                "solver.rtol=1e-6,1e-8"], check=True, stdout=subprocess.DEVNULL)
subprocess.run(["/usr/bin/python3", os.path.join(source, "postprocess", "plot_sweep.py"),
                os.path.join(work, "andrews-sweep.h5"), "-o", system_plots], check=True, stdout=subprocess.DEVNULL)
for name in ("coordinates", "rates", "multipliers", "drift_position", "drift_velocity", "energy", "drift_curves",
             "accuracy_cost", "vs_solver_rtol"):
    expected.append(name)
    path = os.path.join(system_plots, name + ".png")
    if not os.path.exists(path) or mpimg.imread(path).std() < 0.01:
        failures.append(f"{name}.png (Andrews' squeezer) missing or blank")
if failures:
    sys.exit("; ".join(failures))
print(f"{len(expected)} plots present and not blank")
