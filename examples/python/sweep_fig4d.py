#!/usr/bin/env python3
"""A sweep over Fig. 4 (d) (scenarios/fig4d.yaml): random initial offsets
q0 - q_d(0) crossed with SVD thresholds epsilon.

Fig. 4 (d) tracks the whole trajectory through the stretched (singular)
configuration because the joint task takes over the direction the Cartesian
task loses there. The sweep asks whether that holds from other initial
states and for other thresholds epsilon of the truncated pseudoinverse (2)
(footnote 7 uses 0.05): for each run it records the final and the largest
Cartesian error, the rank changes of J-bar_1 and the largest torque.

Runs on the local cores (hitrack.sweep with a process pool), or on a Dask
cluster with --scheduler ADDRESS. Writes into --out (default out/python):
sweep_fig4d_errors.png (the final error per epsilon, and the largest
error of each run against its initial one), sweep_fig4d.csv (the rows) and sweep_fig4d.json (a
digest). Exit code 0 if every run completed, 1 otherwise.

Usage: PYTHONPATH=build/python python3 examples/python/sweep_fig4d.py [--out DIR]
       [--offsets N] [--seed S] [--scheduler tcp://HOST:PORT]
"""

import json
import os
import sys
from pathlib import Path

import numpy as np

from example_support import argument_parser, progress_printer, pyplot as plt

import hitrack

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "fig4d.yaml"
THRESHOLDS = (0.02, 0.05, 0.1)  # epsilon around footnote 7's 0.05
OFFSET_BOUND = 0.05  # rad per joint, the size of the file's own (0.05, -0.05)



def variations(offsets, seed):
    """Every offset with every threshold; the same offsets for each epsilon,
    so that the thresholds are compared on equal starts."""
    rng = np.random.default_rng(seed)
    starts = rng.uniform(-OFFSET_BOUND, OFFSET_BOUND, size=(offsets, 2))
    return [{"initial.q.offset": start, "controller.svd_threshold": epsilon}
            for epsilon in THRESHOLDS for start in starts]


def initial_errors(rows):
    """|f(q0) - f(q_d(0))| of each row, the Cartesian error at t = 0, from the
    scenario's own model (forward kinematics of the frame "ee")."""
    scenario = hitrack.load_scenario(str(SCENARIO))
    model = scenario.model.clone()
    ee = model.find_frame("ee")
    q_start, _, _ = scenario.joint_trajectories["qd"].evaluate(0.0)
    zero = np.zeros(model.dof)

    def tip(q):
        model.update_kinematics(q, zero)
        return model.frame(ee).position[:2].copy()

    target = tip(q_start)
    offsets = rows[["initial.q.offset[0]", "initial.q.offset[1]"]].to_numpy()
    return np.array([np.linalg.norm(tip(q_start + offset) - target) for offset in offsets])


def plot(rows, initial, path):
    """Left: the final error per epsilon. Right: the largest error of each run
    against its initial error; on the diagonal, the initial error is the
    largest one, i.e. the passage through the singular configuration added
    none."""
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.2))
    jitter = np.random.default_rng(0).uniform(-0.15, 0.15, len(rows))
    for n, epsilon in enumerate(THRESHOLDS):
        chosen = (rows["controller.svd_threshold"] == epsilon).to_numpy()
        label = r"$\epsilon$ = %g" % epsilon
        axes[0].plot(n + jitter[chosen], rows.loc[chosen, "ee_position.final_error"], "o",
                     color="C%d" % n, markersize=4, alpha=0.7, label=label)
        axes[1].loglog(initial[chosen], rows.loc[chosen, "ee_position.max_error"], "o",
                       color="C%d" % n, markersize=6 - 1.5 * n, alpha=0.7, label=label)
    # the bound of tests/python/test_sweep.py: the initial error decays by
    # exp(-5) over the final 1 s dwell at D' = 5 Lambda (footnote 7)
    axes[0].axhline(1e-3, color="k", linestyle="--", linewidth=0.8, label="1e-3 m")
    axes[0].set_yscale("log")
    axes[0].set_ylim(1e-9, 1e-2)
    axes[0].set_xticks(range(len(THRESHOLDS)))
    axes[0].set_xticklabels([r"$\epsilon$ = %g" % e for e in THRESHOLDS])
    axes[0].set_ylabel("[m]")
    axes[0].set_title(r"final $\|\tilde{x}_1\|$ (t = 5.5 s)", fontsize=10)
    span = [initial.min(), initial.max()]
    axes[1].loglog(span, span, "k--", linewidth=0.8, label="max = initial")
    axes[1].set_xlabel(r"initial $\|\tilde{x}_1\|$ [m]")
    axes[1].set_ylabel(r"max $\|\tilde{x}_1\|$ over the run [m]")
    axes[1].set_title("largest error against the initial one", fontsize=10)
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Fig. 4 (d) from %d initial states and %d SVD thresholds"
                 % (len(rows) // len(THRESHOLDS), len(THRESHOLDS)), fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    parser = argument_parser(__doc__, "the PNG, CSV and JSON files")
    parser.add_argument("--offsets", type=int, default=16,
                        help="random initial offsets per threshold (default 16)")
    parser.add_argument("--seed", type=int, default=4, help="of the offsets (default 4)")
    parser.add_argument("--scheduler", default=None,
                        help="a Dask scheduler's address; default: the local cores")
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)

    runs = variations(args.offsets, args.seed)
    client = None
    if args.scheduler:
        from dask.distributed import Client  # only needed for a cluster

        client = Client(args.scheduler)

    try:
        rows = hitrack.sweep(SCENARIO, runs, client=client,
                             progress=progress_printer("  %d runs" % len(runs)))
    finally:
        if client is not None:
            client.close()
    if sys.stdout.isatty():
        print()

    written = [os.path.join(args.out, name) for name in
               ("sweep_fig4d_errors.png", "sweep_fig4d.csv", "sweep_fig4d.json")]
    initial = initial_errors(rows)
    plot(rows, initial, written[0])
    rows.to_csv(written[1], index=False)
    digest = {
        "runs": len(rows),
        "completed": int(rows["completed"].sum()),
        # the largest error of a run relative to its initial one (1: the
        # singular passage added no error)
        "max_over_initial_error": float(np.max(rows["ee_position.max_error"] / initial)),
        "per_threshold": {
            str(epsilon): {
                "max_final_error": float(group["ee_position.final_error"].max()),
                "max_error": float(group["ee_position.max_error"].max()),
                "min_rank_changes": int(group["ee_position.rank_changes"].min()),
                "max_abs_tau": float(group["max_abs_tau"].max()),
            }
            for epsilon, group in rows.groupby("controller.svd_threshold")
        },
    }
    with open(written[2], "w", encoding="utf-8") as f:
        json.dump(digest, f, indent=2)

    for epsilon, d in digest["per_threshold"].items():
        print("epsilon = %s: final |x~_1| <= %.3g m, max |x~_1| <= %.3g m, max |tau| = %.3g Nm"
              % (epsilon, d["max_final_error"], d["max_error"], d["max_abs_tau"]))
    for path in written:
        print("wrote", path)
    if digest["completed"] != digest["runs"]:
        print("error: %d of %d runs did not complete" % (digest["runs"] - digest["completed"],
                                                          digest["runs"]), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
