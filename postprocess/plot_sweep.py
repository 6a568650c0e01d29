#!/usr/bin/python3
"""Plot a deltasim design study: each metric against each varied parameter (1-D), heat maps for
2-D grids, a scatter matrix for random studies; failed points marked with red crosses (their
figures are NaN in the file), and for studies with drives the envelope margins first, with a line
at the required margin, points coloured by the verdict (feasible or not). A named zip group
(`[[zip]] name = "motor"`, a label per row) is not plotted as axes of its keys: the first named
group gives one series per label, coloured by label, filled where feasible and hollow where not,
and every named group is an axis of its labels (the first only where nothing else varies).

usage: /usr/bin/python3 postprocess/plot_sweep.py STUDY.h5 -o DIR [--metrics max_abs_tau ...]
Writes PNG files into DIR (Agg backend; needs Debian's python3-h5py and python3-matplotlib).
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import deltasim  # noqa: E402

# The envelope margins and the winding first where the study has drives (docs/sizing.md).
MARGINS = ["rated_torque_margin", "peak_torque_margin", "supply_margin", "shaft_speed_margin",
           "gearbox_rated_torque_margin", "gearbox_peak_torque_margin"]
DEFAULT_METRICS = MARGINS + ["steady_state_winding_temperature", "max_abs_tau", "rms_tau", "max_tracking_error", "rms_tracking_error", "max_abs_current",
                   "rms_current", "max_abs_voltage", "electrical_energy", "max_constraint", "steps"]


def is_margin(name):
    return name.split("/")[-1] in MARGINS


def scalar(values, name=""):
    """A per-run figure: per-motor figures reduce to the largest motor, margins to the smallest."""
    if values.ndim == 2:
        return values.min(axis=1) if is_margin(name) else values.max(axis=1)
    return values.astype(float)


def label(study, name):
    units = study.units(name)
    unit = units[0] if units else ""
    suffix = (" (smallest motor)" if is_margin(name) else " (largest motor)") if study[name].ndim == 2 else ""
    return f"{name.split('/')[-1]}{suffix} [{unit}]"


def required_margin(study):
    """requirements.margin of the study's base case (1 unless it says otherwise)."""
    import tomllib
    try:
        case = tomllib.loads(study.attrs.get("base_case_text") or "")
        return float(case.get("requirements", {}).get("margin", 1.0))
    except (tomllib.TOMLDecodeError, ValueError, TypeError):
        return 1.0


def verdict_colours(study, ok):
    """Per run: green feasible, orange not feasible, blue where the study has no verdict."""
    if "runs/feasible" not in study:
        return np.array(["C0"] * len(ok))
    feasible = study["runs/feasible"] == 1
    return np.where(feasible, "tab:green", "tab:orange")


def text(values):
    return [v.decode() if isinstance(v, bytes) else str(v) for v in values]


def label_groups(study):
    """The named zip groups (docs/studies.md), in study order: {name: (each run's label, the
    parameters its keys make)}."""
    import tomllib
    try:
        definition = tomllib.loads(study.attrs.get("study_text") or "")
    except tomllib.TOMLDecodeError:  # a --vary study records its arguments, not TOML
        return {}
    groups = {}
    for z in definition.get("zip", []):
        if not isinstance(z, dict):
            continue
        names = z.get("name") or []
        keys = [f"runs/parameters/{k}" for k in z.get("keys", [])]
        for name in [names] if isinstance(names, str) else names:  # one name, or a label of each per row
            if f"runs/parameters/{name}" in study:
                groups[name] = (np.array(text(study[f"runs/parameters/{name}"])), keys)
    return groups


def plot_series(ax, x, y, ok, colours, verdicts, labels):
    """Points of one panel: by label where the study has a named group (hollow: not feasible),
    else by the verdict."""
    feasible = colours == "tab:green"
    if labels is not None:
        for k, name in enumerate(dict.fromkeys(labels)):
            sel = ok & (labels == name)
            colour = f"C{k % 10}"
            if np.any(sel & feasible) or not verdicts:
                ax.plot(x[sel & feasible], y[sel & feasible], "o", ms=5, color=colour, label=name)
            if verdicts:
                ax.plot(x[sel & ~feasible], y[sel & ~feasible], "o", ms=5, mfc="none", color=colour,
                        label=f"{name} (not feasible)" if np.any(sel & ~feasible) else None)
            elif np.any(sel & ~feasible):
                ax.plot(x[sel & ~feasible], y[sel & ~feasible], "o", ms=5, color=colour)
    elif verdicts:
        for colour, name in (("tab:green", "feasible"), ("tab:orange", "not feasible")):
            sel = ok & (colours == colour)
            ax.plot(x[sel], y[sel], "o", ms=4, color=colour, label=name)
    else:
        ax.plot(x[ok], y[ok], "o", ms=4)


def save(fig, out):
    fig.tight_layout()
    if getattr(fig, "_suptitle", None) is not None:  # the title in the top 0.5 inch and the axes below it, whatever the height
        height = fig.get_size_inches()[1]
        fig._suptitle.set_y(1 - 0.08 / height)
        fig._suptitle.set_va("top")
        fig.subplots_adjust(top=1 - 0.5 / height)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def one_d(study, metrics, params, ok, out_dir, groups=None):
    colours = verdict_colours(study, ok)
    verdicts = "runs/feasible" in study
    margin = required_margin(study)
    groups = groups or {}
    labels = next(iter(groups.values()))[0] if groups else None  # the first named group colours the series
    for p in params:
        categorical = p in groups
        if categorical:  # against a group's labels: one position per label, in study order
            order = list(dict.fromkeys(groups[p][0]))
            x = np.array([order.index(v) for v in groups[p][0]], dtype=float)
        else:
            x = study[p]
        fig, axes = plt.subplots(len(metrics), 1, figsize=(7, 2.2 * len(metrics)), sharex=True, squeeze=False)
        for ax, m in zip(axes[:, 0], metrics):
            y = scalar(study[m], m)
            plot_series(ax, x, y, ok, colours, verdicts, None if categorical and not verdicts else labels)
            if is_margin(m):
                ax.axhline(margin, color="k", lw=0.9, ls="--", label=f"required margin {margin:g}")
            # Failed runs have no figures (NaN): marked along the bottom of the axes.
            if np.any(~ok):
                ax.plot(x[~ok], np.zeros(np.count_nonzero(~ok)), "x", color="red", ms=7, label="failed",
                        transform=ax.get_xaxis_transform(), clip_on=False)
            ax.set_ylabel(label(study, m), fontsize="small")
            ax.grid(True, alpha=0.3)
        axes[-1, 0].set_xlabel(p.split("/")[-1])
        if categorical:
            axes[-1, 0].set_xticks(range(len(order)), order, rotation=30, ha="right", fontsize="small")
        if np.any(~ok) or verdicts or labels is not None:
            axes[0, 0].legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
        fig.suptitle(f"{study.attrs.get('study_source') or 'sweep'}: against {p.split('/')[-1]}")
        save(fig, os.path.join(out_dir, "vs_" + p.split("/")[-1].replace(".", "_") + ".png"))


def heat_maps(study, metrics, px, py, ok, out_dir):
    xs, ys = np.unique(study[px]), np.unique(study[py])
    for m in metrics:
        grid = np.full((len(ys), len(xs)), np.nan)
        y_all = scalar(study[m], m)
        for k in range(len(y_all)):
            i, j = np.searchsorted(ys, study[py][k]), np.searchsorted(xs, study[px][k])
            grid[i, j] = y_all[k] if ok[k] else np.nan
        fig, ax = plt.subplots(figsize=(7, 5))
        image = ax.pcolormesh(xs, ys, grid, shading="nearest", cmap="viridis")
        fig.colorbar(image, ax=ax, label=label(study, m))
        bad = ~ok
        ax.plot(study[px][bad], study[py][bad], "x", color="red", ms=9, label="failed")
        ax.set_xlabel(px.split("/")[-1])
        ax.set_ylabel(py.split("/")[-1])
        if np.any(bad):
            ax.legend(fontsize="small")
        ax.set_title(label(study, m))
        save(fig, os.path.join(out_dir, "map_" + m.split("/")[-1] + ".png"))


def scatter_matrix(study, metrics, params, ok, out_dir):
    names = params + metrics
    n = len(names)
    fig, axes = plt.subplots(n, n, figsize=(1.8 * n + 1, 1.8 * n + 1), squeeze=False)
    data = [scalar(study[v], v) if v in metrics else study[v].astype(float) for v in names]
    for i in range(n):
        for j in range(n):
            ax = axes[i, j]
            if i == j:
                ax.hist(data[i][ok], bins=15, color="tab:blue", alpha=0.7)
            else:
                ax.plot(data[j][ok], data[i][ok], ".", ms=3)
                ax.plot(data[j][~ok], data[i][~ok], "x", color="red", ms=5)
            ax.tick_params(labelsize=5)
            if i == n - 1:
                ax.set_xlabel(names[j].split("/")[-1], fontsize=6)
            if j == 0:
                ax.set_ylabel(names[i].split("/")[-1], fontsize=6)
    fig.suptitle(f"{study.attrs.get('study_source') or 'sweep'}: {np.count_nonzero(ok)} runs ok, "
                 f"{np.count_nonzero(~ok)} failed")
    save(fig, os.path.join(out_dir, "scatter_matrix.png"))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", help="deltasim sweep HDF5 file")
    parser.add_argument("-o", "--output", default="plots", help="directory for the PNG files")
    parser.add_argument("--metrics", nargs="*", help="metrics to plot (default: those the study has)")
    args = parser.parse_args(argv)
    study = deltasim.read(args.study)
    os.makedirs(args.output, exist_ok=True)
    wanted = args.metrics or DEFAULT_METRICS
    # (A figure no run has, such as a gearbox margin where no gearbox is rated, is all NaN: left out.)
    metrics = [f"runs/{m}" for m in wanted
               if f"runs/{m}" in study and np.isfinite(scalar(study[f"runs/{m}"], m)).any()]
    # The numeric parameters that take more than one value (a one-value axis only fixes a key).
    params = sorted(d for d in study.datasets if d.startswith("runs/parameters/") and study[d].dtype.kind == "f"
                    and len(np.unique(study[d])) > 1)
    # A named zip group's keys are its labels' doing: not axes of their own, but the labels are.
    groups = label_groups(study)
    names = list(groups)
    if names:
        grouped = {k for _, keys in groups.values() for k in keys}
        params = [p for p in params if p not in grouped] + names[1:] or names[:1]
    if not metrics or not params:
        sys.exit(f"{args.study}: no numeric parameters or metrics to plot")
    ok = (study["runs/status"] == 0) & (study["runs/done"] == 1)
    if study.attrs.get("status") != "complete":
        print(f"warning: {args.study} is incomplete: {study.attrs.get('failure')}", file=sys.stderr)
    random = "[random]" in (study.attrs.get("study_text") or "")
    if random and len(params) > 1:
        # What a tolerance study is for: the spread of tracking error and of the drives' peaks.
        first = [m for m in ("runs/max_tracking_error", "runs/max_abs_current", "runs/max_abs_voltage",
                             "runs/max_abs_tau") if m in metrics]
        scatter_matrix(study, (first or metrics)[:4], params, ok, args.output)
    elif (len(params) == 2 and not set(params) & set(names)
          and len(np.unique(study[params[0]])) * len(np.unique(study[params[1]])) == len(ok)):
        heat_maps(study, metrics, params[0], params[1], ok, args.output)
    one_d(study, metrics, params, ok, args.output, groups)
    print(f"plots of {args.study} written to {args.output}/")


if __name__ == "__main__":
    main()
