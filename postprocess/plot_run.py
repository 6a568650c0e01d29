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
from matplotlib.ticker import MaxNLocator  # noqa: E402

# deltasim.read needs only h5py and numpy: the package from the source tree (or an installed one).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import deltasim  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_torque_speed  # noqa: E402


# Motors 2 and 3 (and other columns) often coincide under symmetry: each column gets its own
# colour, dash pattern and sparse markers at staggered samples, so a curve drawn over another
# still shows both.
LINE_STYLES = ("-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1)), (0, (1, 1)))
MARKERS = ("o", "s", "^", "v", "D", "x")


def line_style(k, n_samples, n_lines, markers=12):
    if n_lines == 1:  # nothing to tell apart
        return dict(color="C0", lw=1.6)
    step = max(1, n_samples // markers)
    return dict(color=f"C{k}", ls=LINE_STYLES[k % len(LINE_STYLES)], lw=1.6 if k == 0 else 1.2,
                marker=MARKERS[k % len(MARKERS)], ms=4, markevery=(k * step // 3, step), mfc="none")


def save(fig, out):
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)


def outside_legend(ax):
    """Legend beside the axes, never over the curves."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", borderaxespad=0.0)


def series_figure(run, name, title, out, semilog=False, absolute=False, values=None, columns=None, secondary=None):
    """secondary: (label, factor) for a right-hand axis showing the values times factor."""
    values = run[name] if values is None else values
    columns = run.columns(name) if columns is None else columns
    units = run.units(name)
    fig, ax = plt.subplots(figsize=(9, 4.5))
    values = values if values.ndim == 2 else values[:, None]
    for k in range(values.shape[1]):
        y = np.abs(values[:, k]) if absolute else values[:, k]
        label = columns[k] if k < len(columns) else str(k)
        unit = units[k] if k < len(units) else ""
        (ax.semilogy if semilog else ax.plot)(run.time, y, label=f"{'|' + label + '|' if absolute else label} [{unit}]",
                                              **line_style(k, len(y), values.shape[1]))
    ax.set_xlabel("t [s]")
    ax.set_title(f"{title}\n{run.label}")
    ax.grid(True, which="both", alpha=0.3)
    if secondary:
        label, factor = secondary
        ax.secondary_yaxis("right", functions=(lambda y: y * factor, lambda y: y / factor)).set_ylabel(label)
        ax.legend(loc="upper left", bbox_to_anchor=(1.16, 1.0), fontsize="small", borderaxespad=0.0)
    else:
        outside_legend(ax)
    save(fig, out)


# Axis spans below these are round-off or negligible motion: they are drawn flat on a span this
# wide instead of being stretched to fill the axis (Yp ~ 1e-16 m on a planar move).
MIN_SPAN_FRACTION = 0.2  # of the largest span of the 3D path
MIN_SPAN_MM = 2.0


def span_limits(values, min_span):
    """(low, high) around the values, at least min_span wide, with a small margin."""
    lo, hi = float(np.min(values)), float(np.max(values))
    span = max(hi - lo, min_span) * 1.08
    mid = 0.5 * (lo + hi)
    return mid - span / 2, mid + span / 2


def path_limits(points):
    """Limits of a 3D box with the same scale on every axis (points N x 3 in mm): each axis
    spans its data, at least a fraction of the largest span (and a few mm)."""
    spans = np.ptp(points, axis=0)
    min_span = max(MIN_SPAN_FRACTION * spans.max(), MIN_SPAN_MM)
    return [span_limits(points[:, k], min_span) for k in range(3)]


def path_figure(run, out):
    """Platform path in 3D (equal scale on X, Y, Z) and X, Y, Z against time, each on its own axis;
    the tracked reference p_ref is overlaid where the file has one. Returns the 3D axes."""
    p = 1e3 * run["state/q"][:, :3]  # mm: the scale a pick-and-place cycle is specified in
    ref = 1e3 * run["reference/q"][:, :3] if "reference/q" in run else None
    both = p if ref is None else np.vstack([p, ref])
    names = ("Xp", "Yp", "Zp")
    fig = plt.figure(figsize=(13, 6))
    grid = fig.add_gridspec(3, 2, width_ratios=(1.4, 1.0))
    ax3 = fig.add_subplot(grid[:, 0], projection="3d")
    ax3.plot(p[:, 0], p[:, 1], p[:, 2], color="C0", lw=1.6, label="platform p")
    if ref is not None:
        ax3.plot(ref[:, 0], ref[:, 1], ref[:, 2], color="k", ls="--", lw=1.0, label="reference p_ref")
    # start hollow and larger: a cycle ends where it started
    ax3.plot(*p[0], "o", color="C2", ms=9, mfc="none", mew=2, label="start")
    ax3.plot(*p[-1], "s", color="C3", ms=4, label="end")
    limits = path_limits(both)
    ax3.set_xlim3d(*limits[0])
    ax3.set_ylim3d(*limits[1])
    ax3.set_zlim3d(*limits[2])
    ax3.set_box_aspect([hi - lo for lo, hi in limits])  # 1 mm is as long on every axis
    for axis, c in zip((ax3.xaxis, ax3.yaxis, ax3.zaxis), names):
        axis.set_major_locator(MaxNLocator(nbins=4))  # thin axes get few ticks, not a pile-up
        axis.set_label_text(f"{c} [mm]")
        axis.labelpad = 10
    ax3.set_title("platform path (equal scale on X, Y, Z)")
    ax3.legend(loc="upper left", fontsize="small", framealpha=0.8)
    axes = [fig.add_subplot(grid[0, 1])]
    axes += [fig.add_subplot(grid[k, 1], sharex=axes[0]) for k in (1, 2)]
    for k, (ax, c) in enumerate(zip(axes, names)):
        ax.plot(run.time, p[:, k], color="C0", lw=1.6, label="platform")
        if ref is not None:
            ax.plot(run.time, ref[:, k], color="k", ls="--", lw=1.0, label="reference")
        # own scale per axis, but round-off stays a flat line
        ax.set_ylim(*span_limits(both[:, k], MIN_SPAN_MM))
        ax.set_ylabel(f"{c} [mm]")
        ax.grid(True, alpha=0.3)
        if k < 2:
            ax.tick_params(labelbottom=False)
    axes[0].set_title("platform position")
    axes[0].legend(loc="lower left", bbox_to_anchor=(0.0, 1.12), ncol=2, fontsize="small", frameon=False)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(run.label)
    fig.tight_layout()
    save(fig, out)
    return ax3


def joint_figure(run, name, title, unit_filter, out):
    values, units = run[name], run.units(name)
    fig, ax = plt.subplots(figsize=(9, 4.5))
    shown = [k for k, u in enumerate(units) if u in unit_filter]
    for i, k in enumerate(shown):
        ax.plot(run.time, values[:, k], label=f"{run.columns(name)[k]} [{units[k]}]",
                **line_style(i, len(run.time), len(shown)))
    ax.set_xlabel("t [s]")
    ax.set_title(f"{title}\n{run.label}")
    ax.grid(True, alpha=0.3)
    outside_legend(ax)
    save(fig, out)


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
    save(fig, out)


def tracking_figure(run, out):
    """Tracking error against /reference/q, with the drives' limit events and the payload's
    picks and places marked."""
    q, ref = run["state/q"], run["reference/q"]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for k, c in enumerate(("phi1", "phi2", "phi3")):
        a1.plot(run.time, 1e3 * (q[:, 3 + k] - ref[:, 3 + k]), label=f"{c} - {c}_ref [mrad]",
                **line_style(k, len(run.time), 3))
    a2.plot(run.time, 1e3 * np.linalg.norm(q[:, :3] - ref[:, :3], axis=1), label="|p - p_ref| [mm]")
    if "drive/events" in run and len(run["drive/events"]):
        for t in np.atleast_2d(run["drive/events"])[:, 0]:
            for ax in (a1, a2):
                ax.axvline(t, color="red", alpha=0.3, lw=0.8)
        a1.plot([], [], color="red", alpha=0.3, label="limit engaged/released")
    if "payload/events" in run and len(run["payload/events"]):
        for t, picked in np.atleast_2d(run["payload/events"])[:, :2]:
            for ax in (a1, a2):
                ax.axvline(t, color="green" if picked else "purple", ls="--", alpha=0.5, lw=0.8)
        a1.plot([], [], color="green", ls="--", alpha=0.5, label="payload picked")
        a1.plot([], [], color="purple", ls="--", alpha=0.5, label="payload placed")
    for ax in (a1, a2):
        ax.grid(True, alpha=0.3)
        outside_legend(ax)
    a2.set_xlabel("t [s]")
    a1.set_title(f"tracking error\n{run.label}")
    fig.tight_layout()
    save(fig, out)


def system_figures(run, out):
    """A mechanical system other than the Delta (Andrews' squeezer, your own): its coordinates,
    rates, multipliers, drift and energy, named and in the units its file gives."""
    name = run.attrs["system"]
    joint_figure(run, "state/q", f"{name}: coordinates", set(run.units("state/q")), out("coordinates"))
    joint_figure(run, "state/v", f"{name}: rates", set(run.units("state/v")), out("rates"))
    series_figure(run, "state/lambda", "Lagrange multipliers", out("multipliers"))
    series_figure(run, "diagnostics/constraint", "position constraint drift g(q)", out("drift_position"),
                  semilog=True, absolute=True)
    series_figure(run, "diagnostics/constraint_velocity", "velocity constraint drift G v",
                  out("drift_velocity"), semilog=True, absolute=True)
    if "diagnostics/energy" in run:
        energy = run["diagnostics/energy"]
        series_figure(run, "diagnostics/energy", "energy conservation", out("energy"), values=energy - energy[0],
                      columns=["E(t) - E(0)"])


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
    if "system" in run.attrs:  # not the Delta: no platform, arms or drives
        system_figures(run, out)
        print(f"plots of {args.run} written to {args.output}/")
        return
    path_figure(run, out("platform"))
    # Angles, rates and torques of the arms (after the gearbox); the motor shafts' own are drive/shaft_*.
    joint_figure(run, "state/q", "arm angles", {"rad"}, out("angles"))
    joint_figure(run, "state/v", "arm rates", {"rad/s"}, out("rates"))
    joint_figure(run, "state/v", "platform velocity", {"m/s"}, out("platform_velocity"))
    series_figure(run, "input/tau", "arm torques (after the gearbox)", out("torques"))
    series_figure(run, "state/lambda", "Lagrange multipliers", out("multipliers"))
    # g_i = |d_i|^2 - L2^2 ~ 2 L2 (|d_i| - L2): |g| / (2 L2) is how much forearm i is too long or
    # short (one axis for all: the shortest forearm's, the largest length error)
    L2 = float(np.min(run.attrs["forearm_length"]))
    series_figure(run, "diagnostics/constraint", "position constraint drift g(q)", out("drift_position"),
                  semilog=True, absolute=True, secondary=("forearm length error |g| / (2 L2) [mm]", 1e3 / (2 * L2)))
    series_figure(run, "diagnostics/constraint_velocity", "velocity constraint drift G v",
                  out("drift_velocity"), semilog=True, absolute=True)
    energy = run["diagnostics/energy"]
    series_figure(run, "diagnostics/energy", "energy balance", out("energy"), values=energy - energy[0],
                  columns=["E(t) - E(0), E = T + V - W"])
    if "state/a" not in run:  # an inverse-dynamics file has no integrator steps
        solver_figure(run, out("solver"))
    for name, title in (("drive/current", "motor current"), ("drive/voltage", "motor voltage"),
                        ("drive/shaft_torque", "motor shaft torque Kt i"), ("drive/shaft_speed", "motor shaft speed N phi'")):
        if name in run:
            series_figure(run, name, title, out(name.replace("/", "_")))
    if "drive/shaft_torque" in run:
        plot_torque_speed.torque_speed_figure(run, out("torque_speed"))
    if "reference/q" in run:
        tracking_figure(run, out("tracking"))
    print(f"plots of {args.run} written to {args.output}/")


if __name__ == "__main__":
    main()
