#!/usr/bin/python3
"""Animate a deltasim run: base, arms, forearms and platform moving, from the HDF5 file alone.

usage: /usr/bin/python3 postprocess/animate.py RUN.h5 -o robot.gif [--fps 25] [--speed 1.0]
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


def robot_points(q, L1, rA, rB):
    """Shoulders A_i, elbows B_i, platform corners D_i for one pose (report eq. 5 convention)."""
    theta = 2 * np.pi * np.arange(3) / 3
    u = np.stack([np.cos(theta), np.sin(theta), np.zeros(3)], axis=1)
    p, phi = q[:3], q[3:]
    A = rA * u
    B = (rA + L1 * np.cos(phi))[:, None] * u
    B[:, 2] = -L1 * np.sin(phi)
    D = p + rB * u
    return A, B, D


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run")
    parser.add_argument("-o", "--output", default="robot.gif")
    parser.add_argument("--fps", type=float, default=25.0)
    parser.add_argument("--speed", type=float, default=1.0, help="simulated seconds per real second")
    args = parser.parse_args(argv)
    run = deltasim.read(args.run)
    L1 = float(run.attrs["upper_arm_length"])
    rA, rB = float(run.attrs["base_radius"]), float(run.attrs["platform_radius"])
    q, t = run["state/q"], run.time
    frames = np.searchsorted(t, np.arange(t[0], t[-1] + 1e-12, args.speed / args.fps))
    frames = np.clip(frames, 0, len(t) - 1)

    fig = plt.figure(figsize=(6, 6))
    ax = fig.add_subplot(projection="3d")
    reach = L1 + float(run.attrs["forearm_length"])
    ax.set_xlim(-0.6 * reach, 0.6 * reach)
    ax.set_ylim(-0.6 * reach, 0.6 * reach)
    ax.set_zlim(-reach, 0.1 * reach)
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Y [m]")
    ax.set_zlabel("Z [m]")
    base, = ax.plot([], [], [], "k-", lw=2)
    platform, = ax.plot([], [], [], "-", color="tab:orange", lw=2)
    arms = [ax.plot([], [], [], "-", color="tab:red", lw=3)[0] for _ in range(3)]
    forearms = [ax.plot([], [], [], "-", color="tab:green", lw=1.5)[0] for _ in range(3)]
    path, = ax.plot([], [], [], ":", color="tab:blue", lw=1)
    title = ax.set_title("")

    def draw(k):
        A, B, D = robot_points(q[k], L1, rA, rB)
        ring = lambda P: np.vstack([P, P[:1]])  # noqa: E731
        for line, pts in ((base, ring(A)), (platform, ring(D))):
            line.set_data(pts[:, 0], pts[:, 1])
            line.set_3d_properties(pts[:, 2])
        for i in range(3):
            arms[i].set_data([A[i, 0], B[i, 0]], [A[i, 1], B[i, 1]])
            arms[i].set_3d_properties([A[i, 2], B[i, 2]])
            forearms[i].set_data([B[i, 0], D[i, 0]], [B[i, 1], D[i, 1]])
            forearms[i].set_3d_properties([B[i, 2], D[i, 2]])
        path.set_data(q[: k + 1, 0], q[: k + 1, 1])
        path.set_3d_properties(q[: k + 1, 2])
        title.set_text(f"{run.label}\nt = {t[k]:.3f} s")
        return [base, platform, path, title, *arms, *forearms]

    anim = FuncAnimation(fig, draw, frames=frames, blit=False)
    anim.save(args.output, writer=PillowWriter(fps=args.fps))
    print(f"{len(frames)} frames written to {args.output}")


if __name__ == "__main__":
    main()
