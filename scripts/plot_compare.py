#!/usr/bin/env python3
"""Overlaid plots of a `hitrack compare` folder, one line per controller.

Usage: plot_compare.py COMPARE_DIR

Reads COMPARE_DIR/comparison.json and, per controller, COMPARE_DIR/<name>/log.csv
and COMPARE_DIR/<name>/leakage.csv (written where the leakage was measured).
Writes into COMPARE_DIR:
  errors.png   one panel per task: |x~_i|(t), log scale
  torques.png  max_j |tau_j|(t), and max_j |tau_j(t_k) - tau_j(t_k-1)| (log scale)
  leakage.png  one panel per task with a level below it: |J_i M^-1 (tau - tau')|(t),
               log scale; solid where every level up to i has full rank, faint elsewhere

Needs matplotlib and numpy (Debian: apt-get install python3-matplotlib).
Exit code 0 on success, 1 if the folder cannot be read, 2 for bad usage.
"""

import json
import os
import sys

# plot_run.py's reader and style, imported from beside this file; no bytecode
# cache is written there (an installed scripts/ folder may be read-only)
sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_run import DPI, read_log  # noqa: E402  (also selects the Agg backend)

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PANEL = (6.5, 2.6)  # width, height of one panel
# the same colour for a controller in every figure
COLOURS = ["C%d" % k for k in range(10)]


def colour(k):
    return COLOURS[k % len(COLOURS)]


def mark_stop(ax, run, k):
    """A dotted line in the controller's colour where its run stopped early."""
    if run.get("stopped_at") is not None:
        ax.axvline(run["stopped_at"], color=colour(k), linestyle=":", linewidth=1.2)


def stop_label(run):
    name = run["name"]
    if run.get("completed", True):
        return name
    return "%s (stopped: %s)" % (name, run.get("stop_reason") or "?")


def panels(count, title):
    fig, axes = plt.subplots(count, 1, figsize=(PANEL[0], 1.0 + PANEL[1] * count), sharex=True,
                             squeeze=False)
    axes = axes[:, 0]
    axes[0].set_title(title, fontsize=10)
    axes[-1].set_xlabel("t [s]")
    return fig, axes


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def plot_errors(comparison, logs, out):
    tasks = comparison["controllers"][0]["tasks"]
    fig, axes = panels(len(tasks), "%s: task errors" % comparison["scenario"])
    for i, (ax, task) in enumerate(zip(axes, tasks), start=1):
        for k, run in enumerate(comparison["controllers"]):
            log = logs[run["name"]]
            if log is None:
                continue
            # 1e-16 is below any meaningful error (zeros cannot be drawn on a log scale)
            ax.semilogy(log["t"], np.maximum(log["task%d.error" % i], 1e-16), color=colour(k),
                        linewidth=1.0, label=stop_label(run))
            mark_stop(ax, run, k)
        ax.axhline(comparison["error_threshold"], color="grey", linewidth=0.8, linestyle="--")
        ax.set_ylabel(r"$\|\tilde{x}_{%d}\|$" % i)
        ax.text(0.01, 0.04, "%d. %s (%s, %d)" % (i, task["name"], task["type"], task["dim"]),
                transform=ax.transAxes, fontsize=8,
                bbox=dict(facecolor="white", alpha=0.7, linewidth=0))
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    save(fig, os.path.join(out, "errors.png"))


def plot_torques(comparison, logs, out):
    fig, axes = panels(2, "%s: joint torques" % comparison["scenario"])
    for k, run in enumerate(comparison["controllers"]):
        log = logs[run["name"]]
        if log is None:
            continue
        dof = sum(1 for name in log if name.startswith("tau"))
        tau = np.stack([log["tau%d" % j] for j in range(1, dof + 1)], axis=1)
        t = log["t"]
        axes[0].plot(t, np.max(np.abs(tau), axis=1), color=colour(k), linewidth=1.0,
                     label="%s (max %.3g Nm)" % (stop_label(run), run["max_abs_tau"] or np.nan))
        if len(t) > 1:
            step = np.max(np.abs(np.diff(tau, axis=0)), axis=1)
            axes[1].semilogy(t[1:], np.maximum(step, 1e-12), color=colour(k), linewidth=0.8)
        for ax in axes:
            mark_stop(ax, run, k)
    axes[0].set_ylabel(r"$\max_j |\tau_j|$ [Nm]")
    axes[1].set_ylabel(r"$\max_j |\Delta\tau_j|$ per step [Nm]")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    save(fig, os.path.join(out, "torques.png"))


def plot_leakage(comparison, leakages, out):
    """One panel per task whose leakage was measured by at least one controller."""
    tasks = comparison["controllers"][0]["tasks"]
    shown = [i for i, task in enumerate(tasks, start=1)
             if any(leakages[run["name"]] is not None and
                    ("%s.leakage" % task["name"]) in leakages[run["name"]]
                    for run in comparison["controllers"])]
    if not shown:
        return False
    title = "%s: priority leakage (lower references offset by %g)" % (
        comparison["scenario"], comparison["leakage"]["offset"])
    fig, axes = panels(len(shown), title)
    for ax, i in zip(axes, shown):
        task = tasks[i - 1]
        for k, run in enumerate(comparison["controllers"]):
            leak = leakages[run["name"]]
            key = "%s.leakage" % task["name"]
            if leak is None or key not in leak:
                continue
            # exact zeros (a strict hierarchy at full rank) drawn at 1e-18
            value = np.maximum(leak[key], 1e-18)
            full = leak["%s.full_rank" % task["name"]] > 0
            ax.semilogy(leak["t"], value, color=colour(k), linewidth=0.6, alpha=0.3)
            ax.semilogy(leak["t"], np.where(full, value, np.nan), color=colour(k), linewidth=1.0,
                        label=run["name"])
            mark_stop(ax, run, k)
        ax.set_ylabel(r"$\|\Delta a_{%d}\|$" % i)
        ax.text(0.01, 0.04, "%d. %s (%s, %d); faint: steps at which a level 1..%d lacks rank" %
                (i, task["name"], task["type"], task["dim"], i), transform=ax.transAxes,
                fontsize=8, bbox=dict(facecolor="white", alpha=0.7, linewidth=0))
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    save(fig, os.path.join(out, "leakage.png"))
    return True


def main(argv):
    if len(argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    out = argv[1]
    try:
        with open(os.path.join(out, "comparison.json")) as f:
            comparison = json.load(f)
        logs, leakages = {}, {}
        for run in comparison["controllers"]:
            folder = os.path.join(out, run["name"])
            log = read_log(os.path.join(folder, "log.csv"))
            logs[run["name"]] = log if len(log["t"]) else None
            path = os.path.join(folder, "leakage.csv")
            leakages[run["name"]] = read_log(path) if os.path.exists(path) else None
    except (OSError, ValueError, KeyError) as e:
        print("plot_compare.py: cannot read the comparison in %s: %s" % (out, e), file=sys.stderr)
        return 1
    if not comparison["controllers"] or all(log is None for log in logs.values()):
        print("plot_compare.py: %s has no runs with rows" % out, file=sys.stderr)
        return 1
    plot_errors(comparison, logs, out)
    plot_torques(comparison, logs, out)
    plot_leakage(comparison, leakages, out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
