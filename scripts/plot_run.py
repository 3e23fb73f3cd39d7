#!/usr/bin/env python3
"""Plots of one hitrack run, from RUN_DIR/log.csv and RUN_DIR/summary.json.

Usage: plot_run.py RUN_DIR

Writes into RUN_DIR:
  errors.png   task error norms |x~_i|(t), log scale
  torques.png  joint torques tau_j(t)
  ranks.png    rank of each J-bar_i over time
  bounds.png   bound tasks only: each row against its bounds, active spans shaded
  motion.png   planar arms only: the arm drawn every ~0.1 s (older poses
               fainter) over the desired and the actual end-effector path,
               as in Fig. 4 of the paper

  with a `metrics` section in the scenario (Section VII, Figs. 6-7):
  fig6_charts.png  phi_Y of each Euler chart and the circle coordinates,
                   actual vs desired, with the intervals where each gate is
                   off shaded
  fig7_errors.png  e_O, e_p, e_q over time, log scale
  path3d.png       the end-effector path in 3-D, actual vs desired

Needs matplotlib and numpy (Debian: apt-get install python3-matplotlib).
Exit code 0 on success, 1 if the run folder cannot be read, 2 for bad usage.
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

FIGSIZE = (6.0, 4.0)
DPI = 110


def read_log(path):
    """Columns of log.csv as numpy arrays (the status column as strings)."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = list(reader)
    columns = {}
    for k, name in enumerate(header):
        values = [row[k] for row in rows]
        if name == "status":
            columns[name] = values
        else:
            columns[name] = np.array([float(v) for v in values])
    return columns


def title_of(summary):
    return "%s: %s (%s)" % (summary.get("scenario", "?"), summary.get("controller", "?"),
                            summary.get("law", "?"))


def mark_stop(ax, summary):
    """A vertical line where the run stopped early, labelled with the reason."""
    stopped = summary.get("stopped_at")
    if stopped is None:
        return
    ax.axvline(stopped, color="tab:red", linestyle=":", linewidth=1.2)
    ax.annotate("stopped: %s" % summary.get("stop_reason", "?"), xy=(stopped, 1.0),
                xycoords=("data", "axes fraction"), xytext=(3, -12), textcoords="offset points",
                color="tab:red", fontsize=8)


def task_label(task):
    return "%s (%s, %d)" % (task["name"], task["type"], task["dim"])


def plot_log_norms(t, curves, floor, summary, path, title, ylabel=None):
    """Norms over time on a log scale, one curve per (values, label), values
    below `floor` drawn at it (zeros cannot be drawn on a log scale)."""
    fig, ax = plt.subplots(figsize=FIGSIZE)
    for values, label in curves:
        ax.semilogy(t, np.maximum(values, floor), label=label)
    ax.set_xlabel("t [s]")
    if ylabel is not None:
        ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    mark_stop(ax, summary)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def plot_errors(log, summary, out):
    curves = [(log["task%d.error" % i], task_label(task))
              for i, task in enumerate(summary["tasks"], start=1)]
    # 1e-16 is below any meaningful error
    plot_log_norms(log["t"], curves, 1e-16, summary, os.path.join(out, "errors.png"),
                   title_of(summary), ylabel=r"$\|\tilde{x}_i\|$")


def plot_torques(log, summary, out):
    fig, ax = plt.subplots(figsize=FIGSIZE)
    t = log["t"]
    for j in range(1, summary["robot"]["dof"] + 1):
        ax.plot(t, log["tau%d" % j], label=r"$\tau_{%d}$" % j)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(r"$\tau$ [Nm]")
    ax.set_title("joint torques, max |tau| = %.3g Nm" % (summary.get("max_abs_tau") or math.nan),
                 fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    mark_stop(ax, summary)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "torques.png"), dpi=DPI)
    plt.close(fig)


def plot_ranks(log, summary, out):
    fig, ax = plt.subplots(figsize=FIGSIZE)
    t = log["t"]
    tasks = summary["tasks"]
    for i, task in enumerate(tasks, start=1):
        # a small offset per task keeps equal ranks of different tasks visible
        offset = 0.04 * (i - 1)
        ax.step(t, log["task%d.rank" % i] + offset, where="post", label=task_label(task))
    top = max(task["dim"] for task in tasks)
    ax.set_yticks(range(0, top + 1))
    ax.set_ylim(-0.3, top + 0.3 + 0.04 * len(tasks))
    ax.set_xlabel("t [s]")
    ax.set_ylabel(r"rank $\bar{J}_i$")
    threshold = summary.get("svd_threshold") or 0
    ax.set_title(r"ranks (SVD threshold $\epsilon$ = %g)" % threshold if threshold > 0 else
                 "ranks (no truncation)", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    mark_stop(ax, summary)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "ranks.png"), dpi=DPI)
    plt.close(fig)


def planar_joints(q_rows, lengths):
    """Joint positions (k = 0..n) of a planar arm for each row of q: shape (rows, n+1, 2)."""
    theta = np.cumsum(q_rows, axis=1)
    steps = np.stack([np.cos(theta), np.sin(theta)], axis=2) * np.asarray(lengths)[None, :, None]
    return np.concatenate([np.zeros((q_rows.shape[0], 1, 2)), np.cumsum(steps, axis=1)], axis=1)


def desired_path_task(summary):
    """Index (1-based) of the task whose x_d is the desired end-effector path, or None."""
    candidates = [i for i, task in enumerate(summary["tasks"], start=1)
                  if task.get("type") == "position" and task.get("components") == [0, 1]]
    for i in candidates:
        if summary["tasks"][i - 1].get("frame") == "ee":
            return i
    return candidates[0] if candidates else None


def plot_motion(log, summary, out):
    lengths = summary["robot"]["link_lengths"]
    n = len(lengths)
    t = log["t"]
    q = np.stack([log["q%d" % j] for j in range(1, n + 1)], axis=1)
    finite = np.all(np.isfinite(q), axis=1)
    t, q = t[finite], q[finite]
    if len(t) == 0:
        return
    joints = planar_joints(q, lengths)

    fig, ax = plt.subplots(figsize=(5.0, 5.0))
    # the arm every ~0.1 s, older poses fainter
    dt = np.median(np.diff(t)) if len(t) > 1 else 0.1
    every = max(1, int(round(0.1 / dt))) if dt > 0 else 1
    shown = list(range(0, len(t), every))
    if shown[-1] != len(t) - 1:
        shown.append(len(t) - 1)
    span = max(t[-1] - t[0], 1e-9)
    for k in shown:
        age = (t[k] - t[0]) / span
        ax.plot(joints[k, :, 0], joints[k, :, 1], "-o", color="tab:blue",
                alpha=0.08 + 0.5 * age, linewidth=1.0, markersize=2)
    ax.plot(joints[0, :, 0], joints[0, :, 1], "-o", color="black", linewidth=2.0, markersize=4,
            label="initial configuration")

    desired = desired_path_task(summary)
    if desired is not None:
        xd = log["task%d.xd1" % desired], log["task%d.xd2" % desired]
        # wide and light underneath, so that the actual path stays visible on it
        ax.plot(xd[0], xd[1], "-", color="tab:red", linewidth=4.0, alpha=0.35,
                label="desired path")
    tip = joints[:, -1, :]
    ax.plot(tip[:, 0], tip[:, 1], "-", color="tab:green", linewidth=1.2, label="actual path")
    if summary.get("stopped_at") is not None:
        ax.plot(tip[-1, 0], tip[-1, 1], "x", color="tab:red", markersize=10, markeredgewidth=2,
                label="stopped (%s)" % summary.get("stop_reason", "?"))

    reach = sum(lengths)
    ax.set_xlim(-0.15 * reach, 1.1 * reach)
    ax.set_ylim(-0.15 * reach, 1.1 * reach)
    ax.set_aspect("equal")
    ax.grid(True, alpha=0.3)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title_of(summary), fontsize=10)
    ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "motion.png"), dpi=DPI)
    plt.close(fig)


def gate_off_spans(t, gate):
    """(start, end) intervals where a gate coefficient is 0."""
    spans, start = [], None
    for k in range(len(t)):
        if gate[k] == 0 and start is None:
            start = t[k]
        if gate[k] != 0 and start is not None:
            spans.append((start, t[k]))
            start = None
    if start is not None:
        spans.append((start, t[-1]))
    return spans


def plot_fig6_charts(log, summary, out):
    """Fig. 6: the second Euler angle of each orientation chart and the circle
    coordinates, actual (solid) and desired (dashed); grey = gate off."""
    t = log["t"]
    tasks = summary["tasks"]
    euler = [i for i, task in enumerate(tasks, 1) if task["dim"] == 3 and
             task["type"] in ("euler", "gated")]
    circle = [i for i, task in enumerate(tasks, 1) if task["dim"] == 1 and
              task["type"] in ("circle_x", "circle_y", "gated")]
    fig, axes = plt.subplots(2, 1, figsize=(7.0, 6.0), sharex=True)
    for ax, chosen, component, ylabel in ((axes[0], euler, 2, r"$\phi_Y$ [rad]"),
                                          (axes[1], circle, 1, "[m]")):
        for n, i in enumerate(chosen):
            color = "C%d" % n
            name = tasks[i - 1]["name"]
            ax.plot(t, log["task%d.x%d" % (i, component)], color=color, label=name)
            ax.plot(t, log["task%d.xd%d" % (i, component)], color=color, linestyle="--",
                    label=name + " desired")
            gate = log.get("task%d.gate" % i)
            if gate is not None:
                for a, b in gate_off_spans(t, gate):
                    ax.axvspan(a, b, color=color, alpha=0.08)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_title("orientation charts (shaded: gate off, the chart is not used)", fontsize=10)
    axes[1].set_title("circle charts", fontsize=10)
    axes[1].set_xlabel("t [s]")
    mark_stop(axes[1], summary)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig6_charts.png"), dpi=DPI)
    plt.close(fig)


def plot_fig7_errors(log, summary, out):
    """Fig. 7: the chart-free error norms."""
    curves = []
    for name, label in (("e_O", r"$e_O$ (quaternion vector part)"), ("e_p", r"$e_p$ [m]"),
                        ("e_q", r"$e_q$ [rad]")):
        values = log.get(name)
        if values is not None and np.isfinite(values).any():
            curves.append((values, label))
    plot_log_norms(log["t"], curves, 1e-12, summary, os.path.join(out, "fig7_errors.png"),
                   "orientation, position and configuration errors")


def plot_path3d(log, summary, out):
    fig = plt.figure(figsize=FIGSIZE)
    ax = fig.add_subplot(projection="3d")
    ax.plot(log["pd_x"], log["pd_y"], log["pd_z"], "k--", linewidth=1.0, label="desired")
    ax.plot(log["p_x"], log["p_y"], log["p_z"], color="C0", linewidth=1.2, label="actual")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(fontsize=8)
    ax.set_title("end-effector path", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "path3d.png"), dpi=DPI)
    plt.close(fig)


def plot_bounds(log, summary, out):
    """bounds.png: each row of each bound task against its bounds, with the
    spans where the task had a row active (rank > 0) shaded."""
    rows = [(i, task, a) for i, task in enumerate(summary["tasks"], start=1)
            if task.get("type") == "bounds" for a in range(task["dim"])]
    if not rows:
        return
    t = log["t"]
    fig, axes = plt.subplots(len(rows), 1, figsize=(FIGSIZE[0], 2.6 * len(rows)), sharex=True,
                             squeeze=False)
    for ax, (i, task, a) in zip(axes[:, 0], rows):
        x = log["task%d.x%d" % (i, a + 1)]
        ax.plot(t, x, color="C0", label="%s row %d" % (task["name"], a + 1))
        # the bounds near the motion (a far URDF limit would flatten the curve)
        low, high = float(np.nanmin(x)), float(np.nanmax(x))
        pad = max(0.1, 0.15 * (high - low))
        labelled = False
        for key in ("lower", "upper"):
            bound = task[key][a]
            if bound is not None and math.isfinite(bound) and low - 3 * pad < bound < high + 3 * pad:
                ax.axhline(bound, color="tab:red", linewidth=1.0,
                           label=None if labelled else "bound")
                labelled = True
                low, high = min(low, bound), max(high, bound)
        ax.set_ylim(low - pad, high + pad)
        active = log["task%d.rank" % i] > 0
        edges = np.flatnonzero(np.diff(np.concatenate(([0], active.astype(int), [0]))))
        for k in range(0, len(edges), 2):
            ax.axvspan(t[edges[k]], t[min(edges[k + 1], len(t) - 1)], color="tab:orange",
                       alpha=0.15, label="active" if k == 0 else None)
        ax.set_ylabel("x")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel("t [s]")
    axes[0, 0].set_title("bound tasks: rows, bounds, active spans", fontsize=10)
    mark_stop(axes[0, 0], summary)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "bounds.png"), dpi=DPI)
    plt.close(fig)


def main(argv):
    if len(argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    run = argv[1]
    try:
        with open(os.path.join(run, "summary.json")) as f:
            summary = json.load(f)
        log = read_log(os.path.join(run, "log.csv"))
    except (OSError, ValueError) as e:
        print("plot_run.py: cannot read the run in %s: %s" % (run, e), file=sys.stderr)
        return 1
    if len(log["t"]) == 0:
        print("plot_run.py: %s/log.csv has no rows" % run, file=sys.stderr)
        return 1
    plot_errors(log, summary, run)
    plot_torques(log, summary, run)
    plot_ranks(log, summary, run)
    plot_bounds(log, summary, run)
    if "link_lengths" in summary.get("robot", {}):
        plot_motion(log, summary, run)
    if summary.get("metrics") and "e_O" in log:
        plot_fig6_charts(log, summary, run)
        plot_fig7_errors(log, summary, run)
        plot_path3d(log, summary, run)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
