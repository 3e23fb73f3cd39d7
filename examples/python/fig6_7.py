#!/usr/bin/env python3
"""Figs. 6 and 7 of the paper: the KUKA iiwa 14 (n = 7) with the stack of
Section VII (m = 17), from scenarios/fig6.yaml.

  x1 = beta phi_ZYZ, x2 = phi_XYZ: the orientation through two Euler charts
       (phi_Y,d goes 0 -> pi/2 -> 0, so neither chart alone is regular
       throughout; beta switches phi_ZYZ off near its singularity phi_Y = 0);
  x3 = radius, x4 = b (p_x - p_x0), x5 = p_y - p_y0: the circle of Fig. 5
       through its charts (b switches x4 off in two of the four quadrants);
  x6 = p_z, x7 = q: height and posture.

Fig. 6 shows the charts' signals, Fig. 7 the chart-free error norms e_O
(vector part of the quaternion error), e_p and e_q converging to zero, which
they can because the references are compatible (footnote 3).

Loads the scenario with hitrack.load_scenario, runs it (printing progress),
and plots from result.log. Writes into --out (default out/python):
fig6_charts.png (phi_Y of both Euler charts, the circle coordinates, actual
and desired, gate-off intervals shaded), fig6_gates_ranks.png (gate
coefficients beta, b and the ranks of J-bar_i), fig7_errors.png (e_O, e_p,
e_q, the first 3 s as in the paper and the whole run) and fig6_7.json (the
numbers). Exit code 0 if the run completed, 1 otherwise.

Usage: PYTHONPATH=build/python python3 examples/python/fig6_7.py [--out DIR] [--scenario FILE]
"""

import json
import os
import sys
from pathlib import Path

import numpy as np

from example_support import argument_parser, progress_printer, pyplot as plt

import hitrack

ROOT = Path(__file__).resolve().parents[2]



def task_slices(log):
    """Columns of each task in the stacked x, x_desired, error (m = sum m_i)."""
    offsets = np.concatenate([[0], np.cumsum(log["task_dims"])])
    return [slice(int(a), int(b)) for a, b in zip(offsets[:-1], offsets[1:])]


def quaternion_error(rotation, rotation_desired):
    """The vector part u sin(theta/2) of the unit quaternion (scalar part >= 0)
    of R_e = R R_d^T, rotation by theta about u (include/hitrack/math/
    orientation_error.hpp). From the skew part, R_e - R_e^T = 2 sin(theta) [u]x,
    and cos(theta/2) = sqrt(1 + tr R_e) / 2, which keeps full relative
    precision for small errors (sqrt(3 - tr R_e) would not). theta < pi."""
    error = rotation @ rotation_desired.T
    skew = np.array([error[2, 1] - error[1, 2], error[0, 2] - error[2, 0],
                     error[1, 0] - error[0, 1]])
    return skew / (2.0 * np.sqrt(1.0 + np.trace(error)))


def chart_free_errors(scenario, summary, log):
    """e_O, e_p, e_q of Fig. 7 at every logged step.

    result.log holds the tasks' own quantities but not the metrics columns of
    the command-line tool's log.csv, so they are computed here the way the
    summary's metrics are (docs/scenarios.md, Metrics): the frame's pose from
    the model at the logged q against the frame path, e_O = |vector part of
    the quaternion of R R_d^T| = sin(theta/2), e_p = |p - p_d|, e_q the error
    norm of the posture task. The summary's samples check the result.
    """
    metrics = summary["metrics"]
    model = scenario.model.clone()  # the scenario's own model stays untouched
    frame = model.find_frame(metrics["frame"])
    model.request_frame(frame)
    path = scenario.frame_trajectories[metrics["path"]]
    t, q = log["t"], log["q"]
    e_O, e_p = np.empty(len(t)), np.empty(len(t))
    zero = np.zeros(q.shape[1])
    for k in range(len(t)):
        model.update_kinematics(q[k], zero)
        pose = model.frame(frame)
        desired = path.evaluate(float(t[k]))
        e_p[k] = np.linalg.norm(pose.position - desired.position)
        e_O[k] = np.linalg.norm(quaternion_error(pose.rotation, desired.rotation))
    names = list(log["task_names"])
    e_q = (log["error_norm"][:, names.index(metrics["posture_task"])]
           if metrics.get("posture_task") else np.full(len(t), np.nan))
    return {"e_O": e_O, "e_p": e_p, "e_q": e_q}


def sample_at(t, values, when):
    """The value at the first logged step at or after `when`."""
    k = int(np.searchsorted(t, when - 1e-9))
    return float(values[min(k, len(t) - 1)])


def gate_off_spans(t, gate):
    """(start, end) of the intervals where a gate coefficient is 0."""
    # padded with "on" at both ends, the flips alternate: off starts, off ends
    off = np.concatenate([[0], (gate == 0).astype(int), [0]])
    flips = np.flatnonzero(np.diff(off))
    last = len(t) - 1
    return [(t[a], t[min(b, last)]) for a, b in zip(flips[::2], flips[1::2])]


def plot_charts(log, summary, path):
    """Fig. 6: phi_Y, the second angle of each Euler chart (x1 = beta phi_ZYZ,
    x2 = phi_XYZ), and the circle coordinates x4, x5; solid actual, dashed
    desired; shaded where a chart's gate is off (the chart is not used)."""
    t = log["t"]
    tasks = summary["tasks"]
    slices = task_slices(log)
    euler = [i for i, task in enumerate(tasks) if task["dim"] == 3]
    circle = [i for i, task in enumerate(tasks)
              if task["dim"] == 1 and task["type"] in ("circle_x", "circle_y", "gated")]
    fig, axes = plt.subplots(2, 1, figsize=(8.0, 6.5), sharex=True)
    for ax, chosen, component, ylabel in ((axes[0], euler, 1, r"$\phi_Y$ [rad]"),
                                          (axes[1], circle, 0, "[m]")):
        for n, i in enumerate(chosen):
            color = "C%d" % n
            column = slices[i].start + component
            gate = log["gate"][:, i]
            actual = log["x"][:, column].copy()
            # a gated chart's value is beta x_inner = 0 while off: not drawn there
            actual[gate == 0] = np.nan
            ax.plot(t, actual, color=color, label=tasks[i]["name"])
            ax.plot(t, log["x_desired"][:, column], color=color, linestyle="--",
                    label=tasks[i]["name"] + " desired")
            if not np.all(np.isnan(gate)):
                for a, b in gate_off_spans(t, gate):
                    ax.axvspan(a, b, color=color, alpha=0.1)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
    axes[0].set_title(r"Euler charts: $\phi_Y$ (shaded: $\beta$ = 0)", fontsize=10)
    axes[1].set_title(r"circle charts: $x_4 = b\,(p_x - p_{x0})$, $x_5 = p_y - p_{y0}$ "
                      "(shaded: b = 0)", fontsize=10)
    axes[1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_gates_and_ranks(log, summary, path):
    """The gate coefficients (beta, b) and the rank of each truncated J-bar_i:
    a gated-off task has rank 0 and hands its freedom to the tasks below
    (Proposition 3)."""
    t = log["t"]
    tasks = summary["tasks"]
    fig, axes = plt.subplots(2, 1, figsize=(8.0, 6.0), sharex=True)
    for i, task in enumerate(tasks):
        gate = log["gate"][:, i]
        if not np.all(np.isnan(gate)):
            axes[0].step(t, gate + 0.03 * i, where="post", label=task["name"])
        # a small offset per task keeps equal ranks of different tasks apart
        axes[1].step(t, log["ranks"][:, i] + 0.06 * i, where="post", label=task["name"])
    axes[0].set_ylabel("gate coefficient")
    axes[0].set_yticks([0, 1])
    axes[0].set_title("gates (switches: %s)" % ", ".join(
        "%s %d" % (name, g["count"]) for name, g in summary["switches"]["gates"].items()),
        fontsize=10)
    axes[1].set_ylabel(r"rank $\bar{J}_i$")
    axes[1].set_xlabel("t [s]")
    axes[1].set_title(r"ranks (SVD threshold $\epsilon$ = %g)" % summary["svd_threshold"],
                      fontsize=10)
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, ncol=3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_errors(t, errors, path):
    """Fig. 7: the chart-free error norms, the first 3 s as in the paper
    (left) and the whole run (right)."""
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.0))
    labels = {"e_O": r"$e_O$ (quaternion vector part)", "e_p": r"$e_p$ [m]",
              "e_q": r"$e_q$ [rad]"}
    for ax, window in zip(axes, (3.0, t[-1])):
        shown = t <= window + 1e-9
        for name, values in errors.items():
            if np.isfinite(values).any():
                # below 1e-12 drawn at 1e-12 (a log scale cannot show zero)
                ax.semilogy(t[shown], np.maximum(values[shown], 1e-12), label=labels[name])
        ax.set_xlabel("t [s]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    axes[0].set_title("error norms, first 3 s (as in Fig. 7)", fontsize=10)
    axes[1].set_title("error norms, whole run", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    parser = argument_parser(__doc__, "the PNG and JSON files")
    parser.add_argument("--scenario", default=str(ROOT / "scenarios" / "fig6.yaml"),
                        help="the scenario file (default: scenarios/fig6.yaml)")
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)

    scenario = hitrack.load_scenario(args.scenario)
    print("%s: %s" % (scenario.name, scenario.description))

    # the run calls it about once per wall-clock second
    result = scenario.run(progress=progress_printer("  running"))
    if sys.stdout.isatty():
        print()
    summary, log = result.summary, result.log
    t = log["t"]
    errors = chart_free_errors(scenario, summary, log)

    numbers = {
        "completed": bool(result.completed),
        "stop_reason": result.stop_reason or None,
        "steps": int(result.steps),
        "max_abs_tau": float(result.max_abs_tau),
        "gate_switches": {name: g["count"] for name, g in summary["switches"]["gates"].items()},
        "min_ranks": {task["name"]: task["min_rank"] for task in summary["tasks"]},
        # from the log (this script) and from the run's summary (the library)
        "errors": {name: {"initial": float(values[0]), "at_1s": sample_at(t, values, 1.0),
                          "at_3s": sample_at(t, values, 3.0), "final": float(values[-1])}
                   for name, values in errors.items()},
        "summary_metrics": {name: summary["metrics"][name] for name in errors},
    }
    written = [os.path.join(args.out, name) for name in
               ("fig6_charts.png", "fig6_gates_ranks.png", "fig7_errors.png", "fig6_7.json")]
    plot_charts(log, summary, written[0])
    plot_gates_and_ranks(log, summary, written[1])
    plot_errors(t, errors, written[2])
    with open(written[3], "w", encoding="utf-8") as f:
        json.dump(numbers, f, indent=2)

    outcome = ("completed" if result.completed else
               "stopped at t = %.3f s (%s)" % (result.stopped_at, result.stop_reason))
    print("%s, %d steps, max |tau| = %.3g Nm" % (outcome, result.steps, result.max_abs_tau))
    for name, values in numbers["errors"].items():
        print("  %s: %.3g at t = 0, %.3g at 1 s, %.3g at 3 s, %.3g at the end"
              % (name, values["initial"], values["at_1s"], values["at_3s"], values["final"]))
    for path in written:
        print("wrote", path)
    return 0 if result.completed else 1


if __name__ == "__main__":
    sys.exit(main())
