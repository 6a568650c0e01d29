#!/usr/bin/python3
"""Plot each motor's torque-speed plane of a deltasim run with drives (docs/sizing.md): the
continuous (rated) and peak torque regions up to the speed limit, the line the supply allows
(|R i + Ke w| <= U at steady current, i = tau / Kt), the run's operating points (Kt i, w_m) and its
RMS point (RMS shaft torque at the RMS shaft speed).

usage: /usr/bin/python3 postprocess/plot_torque_speed.py RUN.h5 -o DIR
Writes DIR/torque_speed.png (Agg backend; Debian's python3-h5py and python3-matplotlib).
From Python: `import plot_torque_speed; plot_torque_speed.torque_speed_figure(run, "out.png")`
with `run` from deltasim.read (or deltasim.run, written to a file first).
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

RPM = 60.0 / (2.0 * np.pi)


def envelope(run, motor):
    """The motor's limits from the file's /drive data: rated and peak torque [N m], max speed
    [rad/s], and the supply's line as (speed, torque) arrays over both directions."""
    d = lambda key: float(run.drive_data(key)[motor])  # noqa: E731
    rated, peak, top = d("motor.rated_torque"), d("motor.peak_torque"), d("motor.max_speed")
    kt, ke, r, u = d("motor.torque_constant"), d("motor.back_emf_constant"), d("motor.resistance"), d("current_loop.voltage_limit")
    # Out to the no-load speed U / Ke where that lies beyond the speed limit: where the line bites.
    span = max(top, u / ke) if ke > 0 else top
    w = np.linspace(-span, span, 801)
    # |R tau / Kt + Ke w| <= U: the torques between these two lines are what the supply allows.
    upper = kt * (u - ke * w) / r
    lower = kt * (-u - ke * w) / r
    return dict(rated=rated, peak=peak, top=top, span=span, w=w, upper=upper, lower=lower)


def torque_speed_figure(run, out):
    """One panel per motor; returns the figure's axes (for tests)."""
    torque, speed = run["drive/shaft_torque"], run["drive/shaft_speed"]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), sharey=False)
    for m, ax in enumerate(axes):
        e = envelope(run, m)
        w_rpm = e["w"] * RPM
        ax.fill_between([-e["top"] * RPM, e["top"] * RPM], -e["peak"], e["peak"], color="C1", alpha=0.12,
                        label="peak region")
        ax.fill_between([-e["top"] * RPM, e["top"] * RPM], -e["rated"], e["rated"], color="C2", alpha=0.2,
                        label="continuous (rated) region")
        ax.plot(w_rpm, np.clip(e["upper"], -2 * e["peak"], 2 * e["peak"]), color="C3", lw=1.4, label="supply line")
        ax.plot(w_rpm, np.clip(e["lower"], -2 * e["peak"], 2 * e["peak"]), color="C3", lw=1.4)
        ax.axvline(e["top"] * RPM, color="k", lw=0.8, ls="--")
        ax.axvline(-e["top"] * RPM, color="k", lw=0.8, ls="--", label="max speed")
        ax.plot(speed[:, m] * RPM, torque[:, m], ".", ms=2.5, color="C0", alpha=0.6, label="operating points")
        rms_t = np.sqrt(np.mean(torque[:, m] ** 2))
        rms_w = np.sqrt(np.mean(speed[:, m] ** 2))
        ax.plot([rms_w * RPM], [rms_t], "*", ms=13, color="C4", mec="k", label="RMS point")
        ax.set_xlim(-1.05 * e["span"] * RPM, 1.05 * e["span"] * RPM)
        ax.set_ylim(-1.3 * e["peak"], 1.3 * e["peak"])
        ax.set_xlabel("shaft speed w_m [rpm]")
        ax.set_ylabel("shaft torque Kt i [N m]")
        ax.set_title(f"motor {m + 1}")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="lower left", fontsize=7)
    verdict = run.attrs.get("feasible")
    status = "" if verdict is None else (" - feasible" if int(verdict) else " - NOT feasible")
    limiting = run.attrs.get("limiting", "")
    fig.suptitle(f"{run.label}: torque-speed plane{status}" + (f" ({limiting})" if limiting else ""), fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return axes


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="a deltasim run file with drives")
    parser.add_argument("-o", "--output", default="plots", help="directory for the PNG")
    args = parser.parse_args(argv)
    run = deltasim.read(args.run)
    if "drive/shaft_torque" not in run:
        print(f"plot_torque_speed.py: {args.run} has no drives in the loop (no /drive/shaft_torque)", file=sys.stderr)
        return 2
    os.makedirs(args.output, exist_ok=True)
    out = os.path.join(args.output, "torque_speed.png")
    torque_speed_figure(run, out)
    print(f"torque-speed plot of {args.run} written to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
