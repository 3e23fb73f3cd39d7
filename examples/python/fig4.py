#!/usr/bin/env python3
"""Fig. 4 of the paper from the Python API: a planar 2-DoF arm driven into its
stretched (singular) configuration.

  (a) the desired end-effector path and the arm in its initial configuration;
  (b) the controller of [13] (extended Jacobian inverted), Cartesian position
      only (m = n = 2): it stops when the arm is stretched, where the inverse
      does not exist;
  (c) the proposed controller (truncated weighted pseudoinverse, eq. (2)),
      Cartesian position only (m = n = 2): it passes the singular instant
      with bounded torque but cannot command the lost radial direction, so
      the arm leaves the path (here it coasts onto the other elbow branch and
      is caught again late, with a torque spike);
  (d) the proposed controller with the Cartesian position first and the joint
      coordinates x2 = q as a backup task (m = 4 > n = 2): the whole
      trajectory is tracked.

Everything is built with the Python constructors (model, tasks, references,
controller, plant), not read from the scenario files; the parameters are
those of scenarios/fig4b.yaml, fig4c.yaml and fig4d.yaml (footnote 7: K' =
100 E, D' = 5 Lambda, epsilon = 0.05, explicit Euler at 1 ms).

Writes into --out (default out/python): fig4_paths.png (panels a-d),
fig4_errors.png (error norms, ranks of J-bar_i, torques) and fig4.json (the
numbers of each run). Exit code 0 if every run ends as the paper's figure
shows ((b) stops at the singularity, (c) and (d) complete), 1 otherwise.

Usage: PYTHONPATH=build/python python3 examples/python/fig4.py [--out DIR]
"""

import json
import os
import sys

import numpy as np

from example_support import argument_parser, pyplot as plt

import hitrack

# The arm of scenarios/fig4*.yaml: two 0.5 m links in the horizontal plane
# (no gravity), masses 3 and 2 kg, centres of mass mid-link, inertias about
# them m l^2 / 12.
LINKS = [dict(length=0.5, mass=3.0, com_x=0.25, com_y=0.0, inertia_zz=0.0625),
         dict(length=0.5, mass=2.0, com_x=0.25, com_y=0.0, inertia_zz=0.041666666666666664)]
# q_d(t): quintic segments keeping q1 + q2/2 = 0.5 rad, so that the tip moves
# on a ray from the base, out to the stretched pose q2 = 0 at t = 2 s, a
# dwell, and back.
TIMES = [0.0, 2.0, 2.5, 4.5, 5.5]
WAYPOINTS = [[-0.1, 1.2], [0.5, 0.0], [0.5, 0.0], [-0.1, 1.2], [-0.1, 1.2]]
INITIAL_OFFSET = np.array([0.05, -0.05])  # q0 = q_d(0) + offset, q'0 = 0
DT, DURATION = 1e-3, 5.5
EPSILON = 0.05  # SVD threshold of the truncated pseudoinverse (footnote 7)
SINGULAR_INSTANT = 2.0  # s: q_d reaches the stretched configuration

PANELS = {
    "b": "(b) [13]: Cartesian only, m = n = 2",
    "c": "(c) proposed: Cartesian only, m = n = 2",
    "d": "(d) proposed: Cartesian, then joints, m = 4",
}


def build_run(panel):
    """Model, stack, controller and plant of one panel, all fresh: a
    controller updates its model, tasks and references in place, so runs
    must not share them."""
    arm = hitrack.PlanarArm([hitrack.PlanarLink(**link) for link in LINKS], gravity=0.0)
    qd = hitrack.WaypointTrajectory(TIMES, [np.array(w) for w in WAYPOINTS])
    tip = hitrack.PositionTask("ee_position", arm, "ee", components=[0, 1])
    # x1,d = f(q_d): mapped from the same q_d as x2,d = q_d, hence compatible
    # (Section III-B, footnote 3)
    stack = [hitrack.StackEntry(tip, hitrack.TaskMappedReference(arm, tip, qd),
                                hitrack.TaskGains.defaults(2))]
    if panel == "d":
        joints = hitrack.JointTask("joints", arm)
        stack.append(hitrack.StackEntry(joints, qd, hitrack.TaskGains.defaults(2)))
    law = hitrack.ControlLaw.Decoupled  # (20)
    if panel == "b":
        controller = hitrack.make_inverse_tracker(arm, stack, hitrack.ControllerSettings(law=law))
    else:
        controller = hitrack.make_hierarchical_tracker(
            arm, stack, hitrack.ControllerSettings(law=law, svd_threshold=EPSILON))
    plant = hitrack.ModelPlant(arm, hitrack.Integrator.Euler)
    q_start, _, _ = qd.evaluate(TIMES[0])
    plant.reset(q_start + INITIAL_OFFSET, np.zeros(2))
    return controller, plant


def run(panel):
    controller, plant = build_run(panel)
    result = hitrack.simulate(controller, plant,
                              hitrack.SimulationSettings(dt=DT, duration=DURATION), log=True)
    return result


def tip_paths(q):
    """Joint positions of the arm, shape (N, 3, 2): base, elbow, tip."""
    lengths = np.array([link["length"] for link in LINKS])
    theta = np.cumsum(q, axis=1)
    segments = lengths[None, :, None] * np.stack([np.cos(theta), np.sin(theta)], axis=2)
    return np.concatenate([np.zeros((len(q), 1, 2)), np.cumsum(segments, axis=1)], axis=1)


def numbers(result):
    """What fig4.json records of one run (and the test reads)."""
    log = result.log
    t = log["t"]
    error = log["error_norm"][:, 0]  # |x~_1|, the Cartesian error (m)
    after = t >= SINGULAR_INSTANT
    return {
        "completed": bool(result.completed),
        "stop_reason": result.stop_reason or None,
        "stopped_at": result.stopped_at,
        "steps": int(result.steps),
        "max_abs_tau": float(result.max_abs_tau),
        "final_error": float(error[-1]),
        "max_error": float(np.max(error)),
        "max_error_after_singular_instant": float(np.max(error[after])) if after.any() else None,
        "min_rank_task1": int(np.min(log["ranks"][:, 0])),
        "q_final": [float(v) for v in log["q"][-1]],
        "q_desired_final": [float(v) for v in log["x_desired"][-1, -2:]]
        if log["x"].shape[1] == 4 else None,
    }


def plot_paths(results, path):
    """Fig. 4 (a)-(d): the arm every 0.1 s (older poses fainter), the desired
    and the executed end-effector path."""
    # the desired path x1,d(t) is the same in every panel (from q_d)
    desired = results["d"].log["x_desired"][:, :2]
    fig, axes = plt.subplots(1, 4, figsize=(16.0, 4.4), sharex=True, sharey=True)
    arm0 = tip_paths(results["d"].log["q"][:1])[0]
    axes[0].plot(desired[:, 0], desired[:, 1], color="tab:red", linewidth=4.0, alpha=0.35,
                 label="desired path")
    axes[0].plot(arm0[:, 0], arm0[:, 1], "-o", color="black", linewidth=2.0, markersize=4,
                 label="initial configuration")
    axes[0].set_title("(a) desired path, initial configuration", fontsize=10)
    for ax, panel in zip(axes[1:], "bcd"):
        log = results[panel].log
        t, q = log["t"], log["q"]
        joints = tip_paths(q)
        every = max(1, int(round(0.1 / DT)))
        shown = list(range(0, len(t), every)) + [len(t) - 1]
        for k in shown:
            ax.plot(joints[k, :, 0], joints[k, :, 1], "-", color="tab:blue",
                    alpha=0.08 + 0.5 * t[k] / DURATION, linewidth=1.0)
        ax.plot(desired[:, 0], desired[:, 1], color="tab:red", linewidth=4.0, alpha=0.35,
                label="desired path")
        ax.plot(joints[:, -1, 0], joints[:, -1, 1], color="tab:green", linewidth=1.2,
                label="executed path")
        if not results[panel].completed:
            ax.plot(joints[-1, -1, 0], joints[-1, -1, 1], "x", color="tab:red", markersize=10,
                    markeredgewidth=2, label="stopped (%s)" % results[panel].stop_reason)
        ax.set_title(PANELS[panel], fontsize=10)
    for ax in axes:
        ax.set_aspect("equal")
        ax.set_xlim(-0.15, 1.1)
        ax.set_ylim(-0.15, 1.1)
        ax.grid(True, alpha=0.3)
        ax.set_xlabel("x [m]")
        ax.legend(fontsize=7, loc="lower left")
    axes[0].set_ylabel("y [m]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_errors(results, path):
    """The Cartesian error norm, the ranks of the truncated J-bar_i and the
    torque magnitude over time, per panel."""
    fig, axes = plt.subplots(3, 1, figsize=(8.0, 8.5), sharex=True)
    colors = {"b": "tab:orange", "c": "tab:purple", "d": "tab:green"}
    for panel in "bcd":
        log, color = results[panel].log, colors[panel]
        t = log["t"]
        # errors below 1e-12 drawn at 1e-12 (a log scale cannot show zero)
        # (b) wide underneath: until its stop it coincides with (d)
        width = 3.0 if panel == "b" else 1.2
        axes[0].semilogy(t, np.maximum(log["error_norm"][:, 0], 1e-12), color=color,
                         linewidth=width, label=PANELS[panel])
        for i, name in enumerate(log["task_names"]):
            axes[1].step(t, log["ranks"][:, i] + 0.05 * ("bcd".index(panel)), where="post",
                         color=color, linestyle="-" if i == 0 else ":",
                         label="%s %s" % (panel, name))
        axes[2].semilogy(t, np.maximum(np.max(np.abs(log["tau"]), axis=1), 1e-6), color=color,
                         linewidth=width, label=PANELS[panel])
        if not results[panel].completed:
            for ax in axes:
                ax.axvline(results[panel].stopped_at, color=color, linestyle="--", linewidth=1.0)
    axes[0].set_ylabel(r"$\|\tilde{x}_1\|$ [m]")
    axes[1].set_ylabel(r"rank $\bar{J}_i$")
    axes[1].set_yticks([0, 1, 2])
    axes[2].set_ylabel(r"max$_j |\tau_j|$ [Nm]")
    axes[2].set_xlabel("t [s]")
    axes[0].set_title("Cartesian error, ranks (SVD threshold %g), torques; dashed: stop"
                      % EPSILON, fontsize=10)
    for ax in axes:
        ax.axvspan(SINGULAR_INSTANT, 2.5, color="grey", alpha=0.1)  # q_d stretched (dwell)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    parser = argument_parser(__doc__, "the PNG and JSON files")
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)

    results = {panel: run(panel) for panel in "bcd"}
    summary = {panel: numbers(result) for panel, result in results.items()}
    written = [os.path.join(args.out, name)
               for name in ("fig4_paths.png", "fig4_errors.png", "fig4.json")]
    plot_paths(results, written[0])
    plot_errors(results, written[1])
    with open(written[2], "w", encoding="utf-8") as f:
        json.dump(summary, f, indent=2)

    for panel in "bcd":
        s = summary[panel]
        outcome = ("completed" if s["completed"] else
                   "stopped at t = %.3f s (%s)" % (s["stopped_at"], s["stop_reason"]))
        print("%s: %s; final |x~_1| = %.3g m, max |tau| = %.3g Nm"
              % (PANELS[panel], outcome, s["final_error"], s["max_abs_tau"]))
    for path in written:
        print("wrote", path)

    # the outcomes of the paper's figure: (b) stops at the singularity, (c), (d) run through
    as_in_the_paper = (not summary["b"]["completed"] and summary["b"]["stop_reason"] == "singular"
                       and summary["c"]["completed"] and summary["d"]["completed"])
    if not as_in_the_paper:
        print("error: a run did not end as in Fig. 4 ((b) stops as singular, (c), (d) complete)",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
