#!/usr/bin/python3
"""Plot a `deltasim drift` study: drift curves per formulation and accuracy against cost.

usage: /usr/bin/python3 postprocess/plot_drift.py DRIFT.h5 -o DIR
Writes DIR/drift_curves.png (|g| also as the equivalent forearm length error in mm) and
DIR/accuracy_cost.png (Agg backend, Debian's h5py/matplotlib).
"""
import argparse
import os

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


LINE_STYLES = ("-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1)), (0, (1, 1)))
MARKERS = ("o", "s", "^", "v", "D", "x")


def _text(v):
    return v.decode() if isinstance(v, bytes) else v


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("drift", help="HDF5 file written by deltasim drift")
    parser.add_argument("-o", "--output", default="plots", help="directory for the PNG files")
    args = parser.parse_args(argv)
    os.makedirs(args.output, exist_ok=True)

    with h5py.File(args.drift, "r") as f:
        table = f["drift_table"][()]
        case = _text(f.attrs.get("case_name", "?"))
        # The Delta's shortest forearm (one per chain, or one for all); another system has none.
        L2 = float(np.min(f.attrs["forearm_length"])) if "forearm_length" in f.attrs else None
        system = _text(f.attrs.get("system", "delta"))
        g_unit = "m^2"
        names = [_text(n) for n in table["formulation"]]
        curves = {}
        for name in names:
            g = f[name]
            curves[name] = (g["time"][()], np.abs(g["diagnostics/constraint"][()]).max(axis=1),
                            np.abs(g["diagnostics/constraint_velocity"][()]).max(axis=1))
            g_unit = _text(g["diagnostics/constraint"].attrs["units"][0])

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 7.5), sharex=True)
    floor = 1e-18  # minimal sits at roundoff; keep it visible on a log axis
    for k, name in enumerate(names):
        t, g, gv = curves[name]
        # formulations can lie on top of each other: own dash pattern and staggered sparse markers
        step = max(1, len(t) // 12)
        style = dict(color=f"C{k}", ls=LINE_STYLES[k % len(LINE_STYLES)], lw=1.4, marker=MARKERS[k % len(MARKERS)],
                     ms=4, mfc="none", markevery=(k * step // len(names), step))
        ax1.semilogy(t, np.maximum(g, floor), label=name, **style)
        ax2.semilogy(t, np.maximum(gv, floor), label=name, **style)
    ax1.set_ylabel(f"max_i |g_i| [{g_unit}]")
    if L2 is not None:
        # g_i = |d_i|^2 - L2^2 ~ 2 L2 (|d_i| - L2): to first order forearm i is |g_i| / (2 L2) too long or short
        to_mm = 1e3 / (2 * L2)
        length = ax1.secondary_yaxis("right", functions=(lambda g: g * to_mm, lambda e: e / to_mm))
        length.set_ylabel(f"forearm length error\n|g| / (2 L2) [mm], L2 = {1e3 * L2:g} mm")
    ax2.set_ylabel(f"max_i |(G v)_i| [{g_unit}/s]")
    ax2.set_xlabel("t [s]")
    fig.suptitle(f"constraint drift by formulation\n{case}")
    for ax in (ax1, ax2):
        ax.grid(True, which="both", alpha=0.3)
    # one legend for both panels, in a row above them: never over a curve
    ax1.legend(loc="lower center", bbox_to_anchor=(0.5, 1.02), ncol=len(names), fontsize="small", frameon=False)
    fig.tight_layout()
    fig.savefig(os.path.join(args.output, "drift_curves.png"), dpi=110, bbox_inches="tight")
    plt.close(fig)

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    for k, name in enumerate(names):
        row = table[k]
        for ax, cost in ((ax1, row["steps"]), (ax2, 1e3 * row["wall_seconds"])):
            ax.loglog(cost, max(row["max_angle_deviation"], floor), "o")
            ax.annotate(name, (cost, max(row["max_angle_deviation"], floor)), textcoords="offset points", xytext=(5, 5))
    ax1.set_xlabel("IDA steps")
    ax2.set_xlabel("wall time [ms]")
    for ax in (ax1, ax2):
        ax.set_ylabel("max |phi - phi_reference| [rad]" if system == "delta" else "max |q - q_reference|")
        ax.grid(True, which="both", alpha=0.3)
    reference = "minimal" if system == "delta" else "index1"
    fig.suptitle(f"accuracy against cost (reference: {reference} at 1e-3 times the tolerances)\n{case}")
    fig.tight_layout()
    fig.savefig(os.path.join(args.output, "accuracy_cost.png"), dpi=110)
    plt.close(fig)
    print(f"plots of {args.drift} written to {args.output}/")


if __name__ == "__main__":
    main()
