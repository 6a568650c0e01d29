#!/usr/bin/python3
"""Plot a deltasim size file (docs/sizing.md): per motor, the designs simulated over gearbox and
ratio coloured by their smallest margin (a cross where not feasible); the objective against the
smallest margin with the Pareto front of the feasible designs; and the chosen (best) design's
torque-speed plane, from a run of it (needs the deltasim executable: --deltasim PATH, else
build/deltasim or deltasim on PATH; --no-run leaves it out).

usage: /usr/bin/python3 postprocess/plot_size.py SIZE.h5 -o DIR [--deltasim PATH] [--no-run]
Writes size_region.png, size_pareto.png and size_best_torque_speed.png into DIR (Agg backend;
needs Debian's python3-h5py and python3-matplotlib).
"""
import argparse
import os
import subprocess
import sys
import tempfile
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "python"))
sys.path.insert(0, HERE)
import deltasim  # noqa: E402
from plot_torque_speed import torque_speed_figure  # noqa: E402

MARGINS = ["rated_torque_margin", "peak_torque_margin", "supply_margin", "shaft_speed_margin",
           "gearbox_rated_torque_margin", "gearbox_peak_torque_margin"]


def smallest_margins(size):
    """Per run: the least of its margins over every motor (NaN where none)."""
    stack = [size[f"runs/{m}"] for m in MARGINS if f"runs/{m}" in size]
    with np.errstate(all="ignore"):
        return np.nanmin(np.concatenate(stack, axis=1), axis=1) if stack else np.full(len(size["runs/status"]), np.nan)


def region_figure(size, out):
    motors, gearboxes = np.array(size["runs/parameters/motor"]), np.array(size["runs/parameters/gearbox"])
    ratio = size["runs/parameters/drive.gearbox.ratio"]
    margin = smallest_margins(size)
    ok = (size["runs/status"] == 0) & (size["runs/feasible"] == 1)
    names, boxes = list(dict.fromkeys(motors)), list(dict.fromkeys(gearboxes))
    fig, axes = plt.subplots(1, len(names), figsize=(3.2 * len(names) + 1.5, 3.6), sharey=True, squeeze=False)
    finite = margin[np.isfinite(margin)]
    norm = matplotlib.colors.Normalize(vmin=min(0.5, finite.min()) if finite.size else 0, vmax=max(2.0, finite.max()) if finite.size else 2)
    image = None
    for ax, name in zip(axes[0], names):
        mine = motors == name
        y = np.array([boxes.index(g) for g in gearboxes[mine]], dtype=float)
        image = ax.scatter(ratio[mine & ok], y[ok[mine]], c=margin[mine & ok], cmap="viridis", norm=norm, s=60, marker="o")
        ax.scatter(ratio[mine & ~ok], y[~ok[mine]], c="tab:red", s=40, marker="x", label="not feasible")
        ax.set_title(name)
        ax.set_xlabel("ratio N")
        ax.set_xticks(sorted(set(ratio)), [f"{r:g}" for r in sorted(set(ratio))], fontsize="small", rotation=90)
        ax.grid(True, alpha=0.3)
    axes[0, 0].set_yticks(range(len(boxes)), boxes)
    axes[0, 0].set_ylabel("gearbox")
    if image is not None:
        fig.colorbar(image, ax=axes[0].tolist(), label="smallest margin (limit / need)")
    fig.suptitle(f"designs simulated ({len(size['pruned'])} more pruned before simulating)")
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)


def pareto_figure(size, out):
    objective = size.attrs.get("objective", "mass")
    rank_objective, rank_margin = size["ranking/objective"], size["ranking/smallest_margin"]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(rank_objective, rank_margin, "o", color="tab:blue", ms=5, label="feasible designs")
    # The front: no other design is at least as good on both (less objective, more margin).
    order = np.lexsort((-rank_margin, rank_objective)) if objective != "margin" else np.argsort(-rank_margin)
    front, best = [], -np.inf
    for k in order:
        if rank_margin[k] > best:
            front.append(k)
            best = rank_margin[k]
    if front:
        ax.plot(rank_objective[front], rank_margin[front], "-s", color="tab:orange", ms=6, label="Pareto front")
        top = front[0]
        label = f"{size['ranking/motor'][top]} + {size['ranking/gearbox'][top]} {size['ranking/ratio'][top]:g}:1"
        ax.annotate(label, (rank_objective[top], rank_margin[top]), textcoords="offset points", xytext=(8, -12),
                    fontsize="small")
    units = size.units("ranking/objective")
    ax.set_xlabel(f"{objective} [{units[0] if units else ''}]")
    ax.set_ylabel("smallest margin (limit / need)")
    ax.axhline(1.0, color="k", lw=0.8, ls="--")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title(f"{len(rank_objective)} feasible designs by {objective}")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def best_overrides(size):
    """The --set arguments of the best design: the search's [set] and the design's own values."""
    run = int(size["ranking/run"][0])
    definition = tomllib.loads(size.attrs["study_text"])
    out = []

    def flatten(table, prefix=""):
        for k, v in table.items():
            if isinstance(v, dict):
                flatten(v, f"{prefix}{k}.")
            else:
                out.append(f"{prefix}{k}={v!r}" if not isinstance(v, bool) else f"{prefix}{k}={str(v).lower()}")
    flatten(definition.get("set", {}))
    keys = definition["zip"][0]["keys"]
    for key in keys:
        value = size[f"runs/parameters/{key}"][run]
        # (a Python float's repr: NumPy 2 writes np.float64(...) for its own)
        out.append(f"{key}={float(value)!r}" if isinstance(value, (float, np.floating)) else f"{key}={value}")
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("size", help="deltasim size HDF5 file")
    parser.add_argument("-o", "--output", default="plots", help="directory for the PNG files")
    parser.add_argument("--deltasim", help="path of the deltasim executable (for the best design's torque-speed plot)")
    parser.add_argument("--no-run", action="store_true", help="leave out the best design's torque-speed plot")
    args = parser.parse_args(argv)
    size = deltasim.read(args.size)
    if "ranking/run" not in size:
        sys.exit(f"{args.size}: not a size file (no /ranking): made by deltasim size, or merged from its shards")
    os.makedirs(args.output, exist_ok=True)
    region_figure(size, os.path.join(args.output, "size_region.png"))
    if len(size["ranking/run"]) == 0:
        print(f"{args.size}: no feasible design: no Pareto front or best design to plot", file=sys.stderr)
        return
    pareto_figure(size, os.path.join(args.output, "size_pareto.png"))
    if not args.no_run:
        exe = deltasim.find_executable(args.deltasim)
        if exe is None:
            sys.exit("cannot find the deltasim executable for the best design's run: pass --deltasim PATH, set "
                     "DELTASIM_EXE, or --no-run")
        with tempfile.TemporaryDirectory() as tmp:
            run_file = os.path.join(tmp, "best.h5")
            command = [exe, "run", size.attrs["base_case"], "-q", "-o", run_file]
            for o in best_overrides(size):
                command += ["--set", o]
            subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
            torque_speed_figure(deltasim.read(run_file), os.path.join(args.output, "size_best_torque_speed.png"))
    print(f"plots of {args.size} written to {args.output}/")


if __name__ == "__main__":
    main()
