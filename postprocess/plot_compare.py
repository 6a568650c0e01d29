#!/usr/bin/python3
"""Overlay a run on a reference with the comparison tube, violations marked.

usage: /usr/bin/python3 postprocess/plot_compare.py RUN.h5 REF.h5 [-o DIR] [--signals state/q ...]
       [--deltasim build/deltasim] [deltasim compare options, e.g. --relative 1e-4]
The tube comes from `deltasim compare --report` (one implementation of the tube, in C++).
Writes DIR/compare_<dataset>.png, one figure per dataset with a row per column: the run over the
reference and its tube, and the difference run - reference with the tube drawn around zero.
"""
import argparse
import os
import subprocess
import sys
import tempfile

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# deltasim.read needs only h5py and numpy: the package from the source tree (or an installed one).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import deltasim  # noqa: E402



def find_deltasim(given):
    exe = deltasim.find_executable(given)
    if exe is None:
        sys.exit("cannot find the deltasim executable: pass --deltasim PATH or set DELTASIM_EXE")
    return exe


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run")
    parser.add_argument("reference")
    parser.add_argument("-o", "--output", default="plots")
    parser.add_argument("--signals", nargs="*", default=["state/q", "input/tau", "state/lambda"],
                        help="datasets or columns to draw, separated by spaces or commas as deltasim compare takes "
                             "them (default: state/q input/tau state/lambda; a column: input/tau:tau1)")
    parser.add_argument("--deltasim", help="path of the deltasim executable")
    args, extra = parser.parse_known_args(argv)  # the rest goes to deltasim compare
    extra = [a for a in extra if a != "--"]
    args.signals = [s for arg in args.signals for s in arg.split(",") if s]
    os.makedirs(args.output, exist_ok=True)
    run = deltasim.read(args.run)

    with tempfile.TemporaryDirectory() as tmp:
        report = os.path.join(tmp, "report.h5")
        cmd = [find_deltasim(args.deltasim), "compare", args.run, args.reference, "--report", report,
               "--signals", ",".join(args.signals)] + extra
        verdict = subprocess.run(cmd, capture_output=True, text=True)
        if verdict.returncode == 2:
            sys.exit(verdict.stderr.strip() or verdict.stdout.strip())
        print(verdict.stdout, end="")
        with h5py.File(report, "r") as f:
            groups = {name: {k: f[name][k][()] for k in f[name]} | {"pass": bool(f[name].attrs["pass"])} for name in f}

    written = []
    for dataset in args.signals:
        # A dataset's columns, or the one column named (input/tau:tau1).
        key = dataset.replace("/", ".")
        columns = sorted(n for n in groups if n.startswith(key + ":") or n == key)
        if not columns:
            print(f"plot_compare.py: {dataset}: no signal of that name in the comparison (not in both files?)",
                  file=sys.stderr)
            continue
        dataset = dataset.split(":")[0]
        # Left: the run over the reference and its tube. Right: the difference run - reference with
        # the tube as a band around zero, which stays visible however large the signal is.
        fig, axes = plt.subplots(len(columns), 2, figsize=(14, 2.4 * len(columns)), sharex=True, squeeze=False)
        all_columns, all_units = run.columns(dataset), run.units(dataset)
        units = [all_units[all_columns.index(n.split(":")[1])] if n.split(":")[1] in all_columns and
                 len(all_units) == len(all_columns) else "" for n in columns]
        for (ax, dax), name, unit in zip(axes, columns, units):
            g = groups[name]
            t, ref, actual = g["time"], g["reference"], g["actual"]
            column = name.split(":")[1]
            bad = g["violation"] > 0
            ax.fill_between(t, g["low"], g["high"], color="tab:green", alpha=0.25, label="tube")
            ax.plot(t, ref, color="tab:green", lw=1.6, label="reference")
            ax.plot(t, actual, color="tab:blue", lw=1, ls="--", label="run")
            dax.fill_between(t, g["low"] - ref, g["high"] - ref, color="tab:green", alpha=0.25, label="tube - reference")
            dax.axhline(0.0, color="tab:green", lw=1)
            dax.plot(t, actual - ref, color="tab:blue", lw=1, label="run - reference")
            if np.any(bad):
                ax.plot(t[bad], actual[bad], "x", color="tab:red", ms=4, label="violation")
                dax.plot(t[bad], (actual - ref)[bad], "x", color="tab:red", ms=4, label="violation")
            ax.set_ylabel(f"{column} [{unit}]")
            dax.set_ylabel(f"{column} - ref [{unit}]")
            verdict_text = "pass" if g["pass"] else "FAIL"
            ax.set_title(f"{name.replace('.', '/')}: {verdict_text}", fontsize="small")
            dax.set_title(f"{name.replace('.', '/')} - reference, tube around zero", fontsize="small")
            for a in (ax, dax):
                a.grid(True, alpha=0.3)
                a.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4))
        # legends in a strip above the panels (below the title), off the curves
        height = fig.get_figheight()
        for a, x in zip(axes[0], (0.27, 0.77)):
            fig.legend(*a.get_legend_handles_labels(), loc="center", bbox_to_anchor=(x, 1 - 0.45 / height),
                       ncol=4, fontsize="small", frameon=False)
        for a in axes[-1]:
            a.set_xlabel("t [s]")
        fig.suptitle(f"{run.label} against {os.path.basename(args.reference)}", y=1 - 0.15 / height)
        fig.tight_layout(rect=(0, 0, 1, 1 - 0.5 / height))
        path = os.path.join(args.output, f"compare_{dataset.replace('/', '_')}.png")
        if path in written:  # two columns of one dataset asked for: one figure each
            path = path[:-4] + "_" + columns[0].split(":")[1] + ".png"
        fig.savefig(path, dpi=110, bbox_inches="tight")
        plt.close(fig)
        written.append(path)
    if not written:
        print("plot_compare.py: no plots written: none of the signals asked for was compared", file=sys.stderr)
        return 2
    print(f"comparison plots written to {args.output}/: " + ", ".join(os.path.basename(p) for p in written))
    return verdict.returncode


if __name__ == "__main__":
    sys.exit(main())
