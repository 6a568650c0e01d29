#!/usr/bin/python3
"""Animate a deltasim run: base, arms, forearms and platform moving, from the HDF5 file alone.

usage: /usr/bin/python3 postprocess/animate.py RUN.h5 -o robot.gif [--fps 50] [--speed 1.0]
       [--min-frames 60] [--max-frames 300]
The arms are numbered and coloured as motors 1-3, the platform path is traced as it moves and the
reference path (a tracking run) is drawn faint.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402

# deltasim.read needs only h5py and numpy: the package from the source tree (or an installed one).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import deltasim  # noqa: E402


def per_chain(attrs, name, default=None):
    """A geometry attribute as one value per chain (the file has a scalar where the chains agree)."""
    value = attrs.get(name, default)
    return np.broadcast_to(np.asarray(value, dtype=float), (3,)).copy()


def robot_points(q, L1, rA, rB, theta=None):
    """Shoulders A_i, elbows B_i, platform corners D_i for one pose (report eq. 5 convention); the
    lengths and radii are one per chain (or one for all), theta the chains' angles on the base."""
    theta = 2 * np.pi * np.arange(3) / 3 if theta is None else np.asarray(theta, dtype=float)
    L1, rA, rB = (np.broadcast_to(np.asarray(x, dtype=float), (3,)) for x in (L1, rA, rB))
    u = np.stack([np.cos(theta), np.sin(theta), np.zeros(3)], axis=1)
    p, phi = q[:3], q[3:]
    A = rA[:, None] * u
    B = (rA + L1 * np.cos(phi))[:, None] * u
    B[:, 2] = -L1 * np.sin(phi)
    D = p + rB[:, None] * u
    return A, B, D


def frame_indices(t, fps, speed, min_frames, max_frames):
    """Samples to draw: one per 1/fps of playback at `speed`, but at least min_frames (so a short
    motion is seen in slow motion) and at most max_frames (a long run plays faster)."""
    n = int(round((t[-1] - t[0]) * fps / speed)) + 1
    n = min(max(n, min_frames), max_frames, len(t))
    return np.unique(np.searchsorted(t, np.linspace(t[0], t[-1], n)).clip(0, len(t) - 1))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run")
    parser.add_argument("-o", "--output", default="robot.gif")
    parser.add_argument("--fps", type=float, default=50.0, help="frames per second of playback")
    parser.add_argument("--speed", type=float, default=1.0, help="simulated seconds per real second")
    parser.add_argument("--min-frames", type=int, default=60, help="draw at least this many frames")
    parser.add_argument("--max-frames", type=int, default=300, help="and at most this many (file size)")
    parser.add_argument("--dpi", type=float, default=80.0)
    args = parser.parse_args(argv)
    run = deltasim.read(args.run)
    L1 = per_chain(run.attrs, "upper_arm_length")
    rA, rB = per_chain(run.attrs, "base_radius"), per_chain(run.attrs, "platform_radius")
    theta = per_chain(run.attrs, "chain_angles", 2 * np.pi * np.arange(3) / 3)  # (files before chain_angles)
    q, t = run["state/q"], run.time
    frames = frame_indices(t, args.fps, args.speed, args.min_frames, args.max_frames)
    ref = run["reference/q"][:, :3] if "reference/q" in run else None

    # Limits around everything the robot sweeps, the same scale on every axis (a true picture).
    pts = np.vstack([np.vstack(robot_points(q[k], L1, rA, rB, theta)) for k in frames])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    half = 0.55 * (hi - lo).max()
    mid = 0.5 * (lo + hi)
    fig = plt.figure(figsize=(6, 6))
    ax = fig.add_subplot(projection="3d")
    for set_lim, m in zip((ax.set_xlim3d, ax.set_ylim3d, ax.set_zlim3d), mid):
        set_lim(m - half, m + half)
    ax.set_box_aspect((1, 1, 1))
    # the arms lie on lines 60 degrees apart: looking 30 degrees off each, none is seen end on
    # (the default azimuth -60 looks straight along arm 2)
    ax.view_init(elev=22, azim=-30)
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Y [m]")
    ax.set_zlabel("Z [m]")
    if ref is not None:  # where the platform should go, drawn whole and faint
        ax.plot(ref[:, 0], ref[:, 1], ref[:, 2], "--", color="0.5", lw=0.8, label="reference path")
    base, = ax.plot([], [], [], "k-", lw=2)
    platform, = ax.plot([], [], [], "-", color="tab:orange", lw=2)
    # arm i has the colour of motor i in plot_run.py (C0, C1, C2)
    arms = [ax.plot([], [], [], "-", color=f"C{i}", lw=3, label=f"arm {i + 1} (phi{i + 1})")[0] for i in range(3)]
    forearms = [ax.plot([], [], [], "-", color=f"C{i}", lw=1.2, alpha=0.7)[0] for i in range(3)]
    names = [ax.text(0, 0, 0, str(i + 1), color=f"C{i}", fontsize=12, fontweight="bold") for i in range(3)]
    path, = ax.plot([], [], [], "-", color="tab:purple", lw=1.5, label="platform path")
    ax.legend(loc="upper left", fontsize="small", framealpha=0.8)
    title = ax.set_title("")

    def draw(k):
        A, B, D = robot_points(q[k], L1, rA, rB, theta)
        ring = lambda P: np.vstack([P, P[:1]])  # noqa: E731
        for line, pts in ((base, ring(A)), (platform, ring(D))):
            line.set_data(pts[:, 0], pts[:, 1])
            line.set_3d_properties(pts[:, 2])
        for i in range(3):
            arms[i].set_data([A[i, 0], B[i, 0]], [A[i, 1], B[i, 1]])
            arms[i].set_3d_properties([A[i, 2], B[i, 2]])
            forearms[i].set_data([B[i, 0], D[i, 0]], [B[i, 1], D[i, 1]])
            forearms[i].set_3d_properties([B[i, 2], D[i, 2]])
            names[i].set_position_3d(B[i] + 0.04 * half * (B[i] - A[i]) / L1[i])  # just past the elbow
        path.set_data(q[: k + 1, 0], q[: k + 1, 1])
        path.set_3d_properties(q[: k + 1, 2])
        title.set_text(f"{run.label}\nt = {t[k]:.3f} s")
        return [base, platform, path, title, *arms, *forearms, *names]

    anim = FuncAnimation(fig, draw, frames=frames, blit=False)
    anim.save(args.output, writer=PillowWriter(fps=args.fps), dpi=args.dpi)
    playback = len(frames) / args.fps
    print(f"{len(frames)} frames written to {args.output} ({t[-1] - t[0]:.3g} s simulated in {playback:.3g} s)")


if __name__ == "__main__":
    main()
