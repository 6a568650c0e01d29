#!/usr/bin/python3
"""Plot a deltasim run: platform path, joints, torques, multipliers, drift, energy, solver steps,
and with drives or a tracking controller the motor currents, voltages and tracking error.

usage: /usr/bin/python3 postprocess/plot_run.py RUN.h5 -o DIR
Writes PNG files into DIR (Agg backend; needs Debian's python3-h5py and python3-matplotlib).
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# deltasim.read needs only h5py and numpy: the package from the source tree (or an installed one).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import deltasim  # noqa: E402


def series_figure(run, name, title, out, semilog=False, absolute=False, values=None, columns=None):
    values = run[name] if values is None else values
    columns = run.columns(name) if columns is None else columns
    units = run.units(name)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    values = values if values.ndim == 2 else values[:, None]
    for k in range(values.shape[1]):
        y = np.abs(values[:, k]) if absolute else values[:, k]
        label = columns[k] if k < len(columns) else str(k)
        unit = units[k] if k < len(units) else ""
        (ax.semilogy if semilog else ax.plot)(run.time, y, label=f"{'|' + label + '|' if absolute else label} [{unit}]")
    ax.set_xlabel("t [s]")
    ax.set_title(f"{title}\n{run.label}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def path_figure(run, out):
    q = lambda c: run.column("state/q", c)  # noqa: E731
    fig = plt.figure(figsize=(11, 4.5))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax3.plot(q("Xp"), q("Yp"), q("Zp"))
    ax3.set_xlabel("Xp [m]")
    ax3.set_ylabel("Yp [m]")
    ax3.set_zlabel("Zp [m]")
    ax3.set_title("platform path")
    ax = fig.add_subplot(1, 2, 2)
    for c in ("Xp", "Yp", "Zp"):
        ax.plot(run.time, q(c), label=f"{c} [m]")
    ax.set_xlabel("t [s]")
    ax.set_title("platform position")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.suptitle(run.label)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def joint_figure(run, name, title, unit_filter, out):
    values, units = run[name], run.units(name)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for k, c in enumerate(run.columns(name)):
        if units[k] in unit_filter:
            ax.plot(run.time, values[:, k], label=f"{c} [{units[k]}]")
    ax.set_xlabel("t [s]")
    ax.set_title(f"{title}\n{run.label}")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def solver_figure(run, out):
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    a1.semilogy(run.time[1:], run["solver/step_size"][1:])
    a1.set_ylabel("IDA step size h [s]")
    a1.grid(True, which="both", alpha=0.3)
    a2.step(run.time[1:], run["solver/order"][1:], where="post")
    a2.set_ylabel("IDA order")
    a2.set_xlabel("t [s]")
    a2.grid(True, alpha=0.3)
    s = run.group_attrs.get("solver", {})
    a1.set_title(f"solver: {s.get('steps')} steps, {s.get('residual_evals')} residual, "
                 f"{s.get('jacobian_evals')} Jacobian evaluations\n{run.label}")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def tracking_figure(run, out):
    """Tracking error against /reference/q, with the drives' limit events marked."""
    q, ref = run["state/q"], run["reference/q"]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for k, c in enumerate(("phi1", "phi2", "phi3")):
        a1.plot(run.time, 1e3 * (q[:, 3 + k] - ref[:, 3 + k]), label=f"{c} - {c}_ref [mrad]")
    a2.plot(run.time, 1e3 * np.linalg.norm(q[:, :3] - ref[:, :3], axis=1), label="|p - p_ref| [mm]")
    if "drive/events" in run and len(run["drive/events"]):
        for t in np.atleast_2d(run["drive/events"])[:, 0]:
            for ax in (a1, a2):
                ax.axvline(t, color="red", alpha=0.3, lw=0.8)
        a1.plot([], [], color="red", alpha=0.3, label="limit engaged/released")
    for ax in (a1, a2):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small", loc="best")
    a2.set_xlabel("t [s]")
    a1.set_title(f"tracking error\n{run.label}")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="deltasim HDF5 result")
    parser.add_argument("-o", "--output", default="plots", help="directory for the PNG files")
    args = parser.parse_args(argv)
    run = deltasim.read(args.run)
    os.makedirs(args.output, exist_ok=True)
    out = lambda name: os.path.join(args.output, name + ".png")  # noqa: E731
    if not run.complete:
        print(f"warning: {args.run} is incomplete: {run.attrs.get('failure')}", file=sys.stderr)
    path_figure(run, out("platform"))
    joint_figure(run, "state/q", "motor angles", {"rad"}, out("angles"))
    joint_figure(run, "state/v", "motor rates", {"rad/s"}, out("rates"))
    joint_figure(run, "state/v", "platform velocity", {"m/s"}, out("platform_velocity"))
    series_figure(run, "input/tau", "motor torques", out("torques"))
    series_figure(run, "state/lambda", "Lagrange multipliers", out("multipliers"))
    series_figure(run, "diagnostics/constraint", "position constraint drift g(q)", out("drift_position"),
                  semilog=True, absolute=True)
    series_figure(run, "diagnostics/constraint_velocity", "velocity constraint drift G v",
                  out("drift_velocity"), semilog=True, absolute=True)
    energy = run["diagnostics/energy"]
    series_figure(run, "diagnostics/energy", "energy balance", out("energy"), values=energy - energy[0],
                  columns=["E(t) - E(0), E = T + V - W"])
    solver_figure(run, out("solver"))
    for name in ("drive/current", "drive/voltage"):
        if name in run:
            series_figure(run, name, "motor " + name.split("/")[1], out(name.replace("/", "_")))
    if "reference/q" in run:
        tracking_figure(run, out("tracking"))
    print(f"plots of {args.run} written to {args.output}/")


if __name__ == "__main__":
    main()
