#!/usr/bin/env python3
"""Plots of a `hitrack robustness` result, from DIR/summary.json and DIR/*.csv.

Usage: plot_robustness.py DIR

Writes into DIR (each only if its study was run):
  basin.png         fraction of random starts that converged against the
                    start amplitude, one line per group and q(0) cell
  basin_starts.png  fig4d: the start offsets (q1, q2) of every run, converged
                    or not, Euler at 1 ms beside RK4 at 0.1 ms
  mismatch.png      the largest error after 3 s against the inertial error p
                    (every sample and the median), per scenario and channel
  delay_noise.png   the largest error after 3 s per cell, per scenario
  pushes.png        the peak error and the recovery time per push direction

Needs matplotlib and numpy (Debian: apt-get install python3-matplotlib).
Exit code 0 on success, 1 if DIR cannot be read, 2 for bad usage.
"""

import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

DPI = 110


def number(x):
    """A summary value (number, null, "inf") as a float."""
    if x is None:
        return math.nan
    if isinstance(x, str):
        return math.inf if x == "inf" else -math.inf if x == "-inf" else float(x)
    return float(x)


def read_rows(directory, group_id):
    with open(os.path.join(directory, group_id + ".csv"), newline="") as f:
        return list(csv.DictReader(f))


def chart_free(channels):
    shown = [c for c in channels if c in ("e_O", "e_p", "e_q")]
    return shown or channels


def plot_basin(directory, groups):
    basin = [g for g in groups if g["study"] == "basin"]
    if not basin:
        return
    fig, ax = plt.subplots(figsize=(7.0, 4.2))
    for g in basin:
        by_velocity = {}
        for c in g["cells"]:
            p = c["parameters"]
            by_velocity.setdefault(p.get("velocity", 0.0), []).append(
                (p["amplitude"], c["fraction"], c["trials"]))
        for velocity, points in sorted(by_velocity.items()):
            points.sort()
            label = g["id"] + (", q̇(0) ±%g rad/s" % velocity if velocity > 0 else ", q̇(0) = 0")
            ax.plot([p[0] for p in points], [100 * p[1] for p in points], "o-", label=label)
    ax.set_xscale("log")
    ax.set_xlabel("start amplitude A (rad): q(0) − q_d(0) uniform in ±A per joint; π = whole circle")
    ax.set_ylabel("converged (%)")
    ax.set_ylim(0, 102)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    ax.set_title("Basin: runs with every error below 1e-3 over the last second")
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "basin.png"), dpi=DPI)
    plt.close(fig)

    fig4d = [g for g in basin if g["id"].startswith("basin_fig4d") and "reference_q" in g]
    if not fig4d:
        return
    fig, axes = plt.subplots(1, len(fig4d), figsize=(5.0 * len(fig4d), 4.6), squeeze=False)
    for ax, g in zip(axes[0], fig4d):
        ref = np.array(g["reference_q"])
        rows = read_rows(directory, g["id"])
        offsets, ok = [], []
        for r in rows:
            q0 = np.array([float(v) for v in r["q0"].split()])
            d = q0 - ref
            offsets.append((d + math.pi) % (2 * math.pi) - math.pi)  # the circle's angle
            ok.append(r["converged"] == "1")
        offsets, ok = np.array(offsets), np.array(ok)
        ax.scatter(offsets[ok, 0], offsets[ok, 1], s=2, c="tab:green", label="converged")
        ax.scatter(offsets[~ok, 0], offsets[~ok, 1], s=6, c="tab:red",
                   label="not converged (%d of %d)" % ((~ok).sum(), len(ok)))
        ax.set_xlabel("q1(0) − q_d1(0) (rad)")
        ax.set_ylabel("q2(0) − q_d2(0) (rad)")
        ax.set_title(g["id"], fontsize=9)
        ax.set_aspect("equal")
        ax.legend(fontsize=7, loc="upper right", markerscale=3)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "basin_starts.png"), dpi=DPI)
    plt.close(fig)


def plot_mismatch(directory, groups):
    mismatch = [g for g in groups if g["study"] == "mismatch"]
    if not mismatch:
        return
    fig, axes = plt.subplots(1, len(mismatch), figsize=(5.5 * len(mismatch), 4.2), squeeze=False)
    for ax, g in zip(axes[0], mismatch):
        rows = [r for r in read_rows(directory, g["id"]) if r.get("p", "") != ""]
        for channel in chart_free(g["channels"]):
            column = channel + ".max_after_settle"
            ps = np.array([float(r["p"]) for r in rows])
            es = np.array([float(r[column]) for r in rows])
            line = ax.plot(100 * ps, es, ".", alpha=0.5)[0]
            levels = sorted(set(ps))
            ax.plot([100 * p for p in levels], [np.median(es[ps == p]) for p in levels], "-",
                    color=line.get_color(), label=channel + " (median)")
        ax.set_yscale("log")
        ax.set_xlabel("inertial error p (%), centre of mass up to 1 cm for p > 0")
        ax.set_ylabel("largest error after 3 s (rad, m)")
        ax.set_title(g["id"], fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "mismatch.png"), dpi=DPI)
    plt.close(fig)


def plot_cells(directory, groups, study, filename, value, ylabel):
    chosen = [g for g in groups if g["study"] == study]
    if not chosen:
        return
    fig, axes = plt.subplots(1, len(chosen), figsize=(5.5 * len(chosen), 4.4), squeeze=False)
    for ax, g in zip(axes[0], chosen):
        cells = g["cells"]
        channels = chart_free(g["channels"])
        width = 0.8 / len(channels)
        for k, channel in enumerate(channels):
            ys = [value(c["channels"].get(channel, {})) for c in cells]
            ax.bar(np.arange(len(cells)) + k * width, ys, width, label=channel)
        ax.set_xticks(np.arange(len(cells)) + 0.4 - width / 2)
        ax.set_xticklabels([c["cell"] for c in cells], rotation=25, ha="right", fontsize=7)
        ax.set_yscale("log")
        ax.set_ylabel(ylabel)
        ax.set_title(g["id"], fontsize=9)
        ax.grid(True, axis="y", which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, filename), dpi=DPI)
    plt.close(fig)


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    directory = argv[1]
    try:
        with open(os.path.join(directory, "summary.json")) as f:
            summary = json.load(f)
        groups = summary["groups"]
        plot_basin(directory, groups)
        plot_mismatch(directory, groups)
        plot_cells(directory, groups, "delay_noise", "delay_noise.png",
                   lambda ch: number(ch.get("max_after_settle", {}).get("max")),
                   "largest error after 3 s, worst run (rad, m)")
        plot_cells(directory, groups, "pushes", "pushes.png",
                   lambda ch: number(ch.get("push_peak")), "peak error from the push on (rad, m)")
    except (OSError, KeyError, ValueError) as e:
        print("plot_robustness.py: cannot read %s: %s" % (directory, e), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
