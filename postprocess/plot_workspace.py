#!/usr/bin/python3
"""Plot a deltasim workspace map: XY slices at a few heights and the XZ slice at y = 0, the
reachable region shaded by the condition number of the task-space Jacobian or by the distance to
the singularities, the unreachable region grey, the boundary of the region clear of the case's
safety margins dashed.

usage: /usr/bin/python3 postprocess/plot_workspace.py WORKSPACE.h5 -o DIR [--heights N]
Writes xy_condition.png, xz_condition.png, xy_singularity.png and xz_singularity.png into DIR
(Agg backend; needs Debian's python3-h5py and python3-matplotlib).
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.colors as mcolors  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import deltasim  # noqa: E402

UNREACHABLE = "0.85"  # grey behind the coloured (reachable) cells


def slice_heights(ws, count):
    """Indices of `count` heights spread over the reachable layers (top to bottom)."""
    layers = np.flatnonzero(ws["reachable"].any(axis=(0, 1)))
    if layers.size == 0:
        return []
    picks = np.linspace(layers[0], layers[-1], count + 2)[1:-1] if layers.size > count else layers
    return sorted({int(round(k)) for k in picks}, reverse=True)


def field_and_norm(ws, kind):
    """The coloured field, its normalisation and its colour-bar label."""
    if kind == "condition":
        c = np.where(np.isfinite(ws["condition_number"]), ws["condition_number"], np.nan)
        finite = c[np.isfinite(c)]
        top = max(np.percentile(finite, 98), 1.01) if finite.size else 10.0
        return c, mcolors.LogNorm(vmin=1.0, vmax=top), "condition number of J (p' = J phi') [1], log scale"
    distance = np.fmin(ws["serial_distance"], ws["parallel_distance"])
    return distance, mcolors.Normalize(vmin=0.0, vmax=1.0), "distance to the nearest singularity min(serial, parallel) [1]"


def draw(ax, horizontal, vertical, field, reachable, safe, norm, cmap):
    """One slice: rows of `field` along `horizontal`, columns along `vertical`."""
    ax.set_facecolor(UNREACHABLE)
    image = ax.pcolormesh(horizontal, vertical, np.ma.masked_invalid(np.where(reachable, field, np.nan)).T,
                          norm=norm, cmap=cmap, shading="nearest")
    if reachable.any() and not reachable.all():
        ax.contour(horizontal, vertical, reachable.T.astype(float), levels=[0.5], colors="k", linewidths=0.8)
    if safe.any() and not safe.all() and (safe != reachable).any():
        ax.contour(horizontal, vertical, safe.T.astype(float), levels=[0.5], colors="w", linewidths=0.8,
                   linestyles="dashed")
    ax.set_aspect("equal")
    return image


def title(ws):
    a = ws.attrs
    return (f"{a.get('case_name', '?')}: workspace on {a.get('resolution', '?')}^3 points, "
            f"reachable volume {a.get('reachable_volume', float('nan')):.3g} m^3")


def xy_figure(ws, kind, heights, out):
    field, norm, label = field_and_norm(ws, kind)
    reachable, safe = ws["reachable"] == 1, ws["safe"] == 1
    cols = max(1, min(len(heights), 2))
    rows = max(1, (len(heights) + cols - 1) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 4.8 * rows), squeeze=False, layout="constrained")
    image = None
    for ax, k in zip(axes.flat, heights):
        image = draw(ax, ws["x"], ws["y"], field[:, :, k], reachable[:, :, k], safe[:, :, k], norm, "viridis")
        ax.set_title(f"z = {ws['z'][k]:.3f} m")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    for ax in list(axes.flat)[len(heights):]:
        ax.axis("off")
    if image is not None:
        fig.colorbar(image, ax=axes.ravel().tolist(), label=label, shrink=0.85)
    fig.suptitle(title(ws) + "\nXY slices; grey: unreachable; black: its edge; dashed white: safety margins")
    fig.savefig(out, dpi=110)
    plt.close(fig)


def xz_figure(ws, kind, out):
    field, norm, label = field_and_norm(ws, kind)
    reachable, safe = ws["reachable"] == 1, ws["safe"] == 1
    j = int(np.argmin(np.abs(ws["y"])))
    fig, ax = plt.subplots(figsize=(9, 5.2), layout="constrained")
    image = draw(ax, ws["x"], ws["z"], field[:, j, :], reachable[:, j, :], safe[:, j, :], norm, "viridis")
    ax.axhline(0.0, color="0.3", linewidth=1.0)  # the base plane
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_title(f"{title(ws)}\nXZ slice at y = {ws['y'][j]:.3f} m; grey: unreachable; dashed white: safety margins")
    fig.colorbar(image, ax=ax, label=label, shrink=0.9)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("workspace", help="HDF5 file from deltasim workspace")
    parser.add_argument("-o", "--output", default="plots", help="directory for the PNG files")
    parser.add_argument("--heights", type=int, default=4, help="number of XY slices (default 4)")
    args = parser.parse_args()
    ws = deltasim.read(args.workspace)
    if "reachable" not in ws:
        sys.exit(f"{args.workspace}: not a workspace file (no /reachable): make one with deltasim workspace")
    os.makedirs(args.output, exist_ok=True)
    heights = slice_heights(ws, max(1, args.heights))
    if not heights:
        sys.exit(f"{args.workspace}: no grid point is reachable; nothing to plot")
    written = []
    for kind in ("condition", "singularity"):
        for name, draw_figure in ((f"xy_{kind}", lambda o, k=kind: xy_figure(ws, k, heights, o)),
                                  (f"xz_{kind}", lambda o, k=kind: xz_figure(ws, k, o))):
            path = os.path.join(args.output, name + ".png")
            draw_figure(path)
            written.append(path)
    print(f"{len(written)} plots -> {args.output}")


if __name__ == "__main__":
    main()
