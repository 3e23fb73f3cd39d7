#!/usr/bin/env python3
"""The epsilon study: the SVD threshold of the hierarchy swept on Fig. 4 (c),
Fig. 4 (d) and Fig. 6, with singular values below it truncated (the paper's
inverse) or damped.

The proposed controller inverts J-bar_i R^-1 (M = R^T R) with its singular
values sigma <= epsilon set to zero (eq. (2), footnote 7: epsilon = 0.05).
The paper's conclusion leaves open what damping would do instead; the
`hierarchical_damped` controller runs the same law (20) on a hierarchy that
keeps those directions with the damped gain sigma / (sigma^2 + lambda^2),
lambda^2 = lambda_max^2 (1 - sigma^2 / epsilon^2) (DampedGramInverse). This
script runs every scenario once per (inversion, epsilon) with the scenario
files unchanged otherwise (gains, task scaling, initial state, duration) and
writes what each run did (docs/epsilon.md reads a full run):

  results.json  every run: completed / stop reason, max |tau| (over joints and
                steps) and when, max |delta tau| between consecutive steps,
                per task the max and final error norm and its ranks, for a
                scenario with `metrics` (Fig. 6) the chart-free e_O, e_p, e_q
                at 3 s, at the end and their max after 3 s, and wall times
  results.csv   the same, one flat row per run
  table.md      per scenario: the headline numbers per epsilon and inversion
  epsilon_max_tau.png, epsilon_tracking.png, epsilon_fig6_metrics.png (with
                a `metrics` scenario): the numbers against epsilon, log-log

Inversions (--inversions):
  truncated     `hierarchical`: sigma <= epsilon dropped (the paper's)
  damped        `hierarchical_damped` with lambda_max = epsilon: the damping
                scales with the band, and then sigma^2 + lambda^2 = epsilon^2
                inside it, so the gain sigma f(sigma^2) = sigma / epsilon^2
                falls linearly from 1/epsilon at the edge (where it meets
                1/sigma: continuous) to 0, never above the bound 1/epsilon of
                the truncated gain
  damped_fixed  `hierarchical_damped` with lambda_max = --fixed-damping
                (default 0.05, the controller's default), whatever epsilon

A run that stops early (a torque or velocity bound, a singular step) is a
result, recorded with its stop reason, not a failure of the script.

Usage: PYTHONPATH=build/python /usr/bin/python3 scripts/epsilon_study.py
       [--out DIR] [--quick] [--jobs N] [--epsilons E1,E2,...]
       [--scenarios fig4c,fig4d,fig6] [--inversions truncated,damped,damped_fixed]
       [--fixed-damping L]
Exit code 0 when every run was made (whatever its outcome), 1 if the study
could not run or write its files, 2 for bad arguments.
"""

import argparse
import csv
import hashlib
import json
import math
import multiprocessing
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENARIO_DIR = ROOT / "scenarios"

DEFAULT_SCENARIOS = ("fig4c", "fig4d", "fig6")
# 1-2-3-5 per decade over four decades around footnote 7's 0.05: down to
# where a truncated inverse's gains (up to 1/ε) are four orders above the
# paper's, up to 1, where the threshold cuts into every task's well-conditioned
# directions (Fig. 6's smallest nonzero singular values are about 0.25)
DEFAULT_EPSILONS = (1e-4, 2e-4, 3e-4, 5e-4, 1e-3, 2e-3, 3e-3, 5e-3, 0.01, 0.02, 0.03, 0.05,
                    0.1, 0.2, 0.3, 0.5, 1.0)
# --quick: both ends and the paper's value, on durations that still contain
# the singular passage of Fig. 4 (q_d stretched at 2 s, the return from
# 2.5 s, and in (c) the catch when the singular value climbs back over
# ε = 0.05, near 3.3 s) and the start of the circle of Fig. 6 (t = 3 s, so
# that e at 3 s and the max after it exist)
QUICK_EPSILONS = (1e-4, 0.05, 0.2)
QUICK_DURATIONS = {"fig4c": 3.5, "fig4d": 3.5, "fig6": 3.5}
QUICK_DEFAULT_DURATION = 3.5
PAPER_EPSILON = 0.05  # footnote 7

INVERSIONS = {
    # key: (controller, label for plots and tables)
    "truncated": ("hierarchical", "truncation"),
    "damped": ("hierarchical_damped", "damping, λ_max = ε"),
    "damped_fixed": ("hierarchical_damped", "damping, λ_max = %g"),
}
METRIC_NORMS = ("e_O", "e_p", "e_q")
METRIC_SAMPLES = ("at_3s", "max_after_3s", "final")


class UsageError(Exception):
    """A bad command-line argument (exit code 2)."""


# ---------------------------------------------------------------- arguments


def parse_arguments(argv):
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog="Writes results.json, results.csv, table.md and PNG plots into --out.")
    parser.add_argument("--out", default=os.path.join("out", "epsilon_study"),
                        help="output folder (default: out/epsilon_study; created)")
    parser.add_argument("--quick", action="store_true",
                        help="three epsilons (%s) and short runs (%s), for a test"
                        % (", ".join("%g" % e for e in QUICK_EPSILONS),
                           ", ".join("%s %g s" % kv for kv in QUICK_DURATIONS.items())))
    parser.add_argument("--jobs", default="1",
                        help="runs in parallel, each in its own process (default 1)")
    parser.add_argument("--epsilons", default=None,
                        help="comma-separated thresholds > 0 (default: %s; --quick: %s)"
                        % (",".join("%g" % e for e in DEFAULT_EPSILONS),
                           ",".join("%g" % e for e in QUICK_EPSILONS)))
    parser.add_argument("--scenarios", default=",".join(DEFAULT_SCENARIOS),
                        help="comma-separated names of scenarios/<name>.yaml or paths of "
                        "scenario files (default: %s)" % ",".join(DEFAULT_SCENARIOS))
    parser.add_argument("--inversions", default=",".join(INVERSIONS),
                        help="comma-separated, of %s (default: all)" % ", ".join(INVERSIONS))
    parser.add_argument("--fixed-damping", default="0.05",
                        help="lambda_max of damped_fixed (> 0, default 0.05)")
    args = parser.parse_args(argv)
    try:
        args.jobs = _positive_int(args.jobs, "--jobs")
        args.fixed_damping = _positive_float(args.fixed_damping, "--fixed-damping")
        args.epsilons = _epsilons(args.epsilons, args.quick)
        args.scenarios = _scenarios(args.scenarios)
        args.inversions = _names(args.inversions, "--inversions", INVERSIONS)
        if os.path.exists(args.out) and not os.path.isdir(args.out):
            raise UsageError("--out %s exists and is not a folder" % args.out)
    except UsageError as e:
        parser.error(str(e))  # exit code 2 with the usage line
    return args


def _positive_int(text, option):
    try:
        value = int(text)
    except ValueError:
        raise UsageError("%s expects a whole number >= 1, got '%s'" % (option, text)) from None
    if value < 1:
        raise UsageError("%s expects a whole number >= 1, got %d" % (option, value))
    return value


def _positive_float(text, option):
    try:
        value = float(text)
    except ValueError:
        raise UsageError("%s expects a number > 0, got '%s'" % (option, text)) from None
    if not (math.isfinite(value) and value > 0.0):
        raise UsageError("%s expects a finite number > 0, got '%s'" % (option, text))
    return value


def _epsilons(text, quick):
    if text is None:
        return list(QUICK_EPSILONS if quick else DEFAULT_EPSILONS)
    items = [t.strip() for t in text.split(",")]
    if not all(items):
        raise UsageError("--epsilons expects comma-separated numbers, got '%s'" % text)
    values = [_positive_float(t, "--epsilons") for t in items]
    if len(set(values)) != len(values):
        raise UsageError("--epsilons lists a value twice: '%s'" % text)
    return sorted(values)


def _scenarios(text):
    """(name, path) per entry: a bare name is scenarios/<name>.yaml."""
    items = [t.strip() for t in text.split(",")]
    if not all(items):
        raise UsageError("--scenarios expects comma-separated names, got '%s'" % text)
    result = []
    for item in items:
        path = Path(item)
        if path.suffix not in (".yaml", ".yml"):
            path = SCENARIO_DIR / (item + ".yaml")
        if not path.is_file():
            known = sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))
            raise UsageError("--scenarios: no scenario file %s (names in %s: %s)"
                             % (path, SCENARIO_DIR, ", ".join(known)))
        result.append((path.stem, str(path.resolve())))
    names = [n for n, _ in result]
    if len(set(names)) != len(names):
        raise UsageError("--scenarios names a scenario twice: '%s'" % text)
    return result


def _names(text, option, known):
    items = [t.strip() for t in text.split(",")]
    for item in items:
        if item not in known:
            raise UsageError("%s: unknown '%s' (expected a comma-separated list of %s)"
                             % (option, item, ", ".join(known)))
    if len(set(items)) != len(items):
        raise UsageError("%s names one twice: '%s'" % (option, text))
    return items


# ---------------------------------------------------------------- runs


def inversion_label(inversion, fixed_damping):
    label = INVERSIONS[inversion][1]
    return label % fixed_damping if "%" in label else label


def plan(args):
    """Every run of the study, in the order of the output: scenario, epsilon,
    inversion (so that the inversions at one epsilon sit side by side)."""
    runs = []
    for name, path in args.scenarios:
        for epsilon in args.epsilons:
            for inversion in args.inversions:
                damping = {"truncated": None, "damped": epsilon,
                           "damped_fixed": args.fixed_damping}[inversion]
                runs.append({"scenario": name, "path": path, "inversion": inversion,
                             "controller": INVERSIONS[inversion][0], "epsilon": epsilon,
                             "damping": damping,
                             "duration": (QUICK_DURATIONS.get(name, QUICK_DEFAULT_DURATION)
                                          if args.quick else None)})
    return runs


# A worker keeps each scenario file it has loaded: loading Fig. 6 generates its
# q_d by inverse kinematics, which would otherwise be repeated for every run.
# Scenario.run() builds a fresh controller and plant every time, so runs on
# one loaded scenario do not influence each other.
_LOADED = {}


def configured_scenario(run):
    """The loaded scenario of `run` with its epsilon, damping and duration set
    (everything else as in the file)."""
    import hitrack  # in the worker: spawned processes import it themselves

    if run["path"] not in _LOADED:
        loaded = hitrack.load_scenario(run["path"])
        # with the file's own duration, before any --quick shortening
        _LOADED[run["path"]] = (loaded, loaded.simulation.duration)
    scenario, file_duration = _LOADED[run["path"]]
    settings = scenario.controller_settings
    settings.svd_threshold = run["epsilon"]
    if run["damping"] is not None:
        settings.damping = run["damping"]
    scenario.controller_settings = settings
    simulation = scenario.simulation
    simulation.duration = (min(run["duration"], file_duration)
                           if run["duration"] is not None else file_duration)
    scenario.simulation = simulation
    return scenario


def execute(run):
    """One run: the record of results.json (plain numbers, None for
    non-finite ones)."""
    import numpy as np

    import hitrack

    start = time.perf_counter()
    scenario = configured_scenario(run)
    outcome = scenario.run(controller=run["controller"], log=True)
    summary, log = outcome.summary, outcome.log
    # the torques of the steps that gave a command (a step that stops the run
    # with an unusable status is logged, but its tau was never applied, and
    # the run's max |tau| does not count it either)
    usable = np.array([hitrack.usable(hitrack.StepStatus(int(s))) for s in log["status"]],
                      dtype=bool)
    tau, t = log["tau"][usable], log["t"][usable]
    abs_tau = np.abs(tau).max(axis=1) if len(tau) else np.zeros(0)
    dtau = np.abs(np.diff(tau, axis=0)).max(axis=1) if len(tau) > 1 else np.zeros(0)
    record = {key: run[key] for key in ("scenario", "inversion", "controller", "epsilon",
                                        "damping")}
    record.update({
        "duration": scenario.simulation.duration,
        "completed": bool(outcome.completed),
        "stop_reason": outcome.stop_reason,
        "stopped_at": _finite(outcome.stopped_at),
        "diverged": bool(outcome.diverged),
        "steps": int(outcome.steps),
        "max_abs_tau": _finite(outcome.max_abs_tau),
        # the simulator's divergence guard: a run stops once a |τ| exceeds it
        "max_abs_tau_bound": scenario.simulation.max_abs_tau,
        "max_abs_tau_time": _time(t[int(np.argmax(abs_tau))]) if len(abs_tau) else None,
        # between consecutive control steps (dt apart), over joints
        "max_abs_dtau": _finite(dtau.max()) if len(dtau) else None,
        "max_abs_dtau_time": _time(t[int(np.argmax(dtau)) + 1]) if len(dtau) else None,
        "tasks": [dict({key: _finite(task[key]) if isinstance(task[key], float) else task[key]
                        for key in ("name", "dim", "max_error", "final_error", "min_rank",
                                    "final_rank", "rank_changes",
                                    "closest_singular_value_to_threshold")},
                       **_rank_change_times(log, i))
                  for i, task in enumerate(summary["tasks"])],
        "metrics": None,
        "wall_seconds": outcome.wall_seconds,  # the closed loop alone
    })
    if summary.get("metrics"):
        record["metrics"] = {norm: {sample: _finite(summary["metrics"][norm][sample])
                                    for sample in METRIC_SAMPLES}
                             for norm in METRIC_NORMS}
    record["run_seconds"] = time.perf_counter() - start  # with loading and the log
    return record


def _rank_change_times(log, level):
    """When the rank of J-bar_i first and last changed (None if it never did):
    to set a torque spike (max_abs_dtau_time) beside the rank changes of the
    levels, e.g. a lower task taking over a direction the one above lost."""
    import numpy as np

    ranks = log["ranks"][:, level]
    changes = np.nonzero(ranks[1:] != ranks[:-1])[0] + 1
    if len(changes) == 0:
        return {"first_rank_change_time": None, "last_rank_change_time": None}
    return {"first_rank_change_time": _time(log["t"][changes[0]]),
            "last_rank_change_time": _time(log["t"][changes[-1]])}


def _time(t):
    """A step's time k·dt to 1e-9 s, without the round-off of the product."""
    return round(float(t), 9)


def _finite(x):
    """A float for JSON: None for None, NaN and infinities."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def describe(run):
    damping = "" if run["damping"] is None else ", λ_max = %g" % run["damping"]
    return "%s %s ε = %g%s" % (run["scenario"], run["controller"], run["epsilon"], damping)


def outcome_text(record):
    if record["completed"]:
        state = "completed"
    else:
        state = "stopped at %.3f s (%s)" % (record["stopped_at"] or float("nan"),
                                              record["stop_reason"])
    return "%s, max |τ| = %.4g N m, %.1f s" % (state, record["max_abs_tau"] or float("nan"),
                                              record["run_seconds"])


def run_all(runs, jobs):
    """The records of `runs`, in their order; a line per finished run on stderr."""
    total = len(runs)
    records = [None] * total
    done = 0

    def report(index, record):
        nonlocal done
        done += 1
        print("[%d/%d] %s: %s; %d left" % (done, total, describe(runs[index]),
                                           outcome_text(record), total - done),
              file=sys.stderr, flush=True)

    if jobs == 1:
        for index, run in enumerate(runs):
            print("[%d/%d] running %s ..." % (done + 1, total, describe(run)),
                  file=sys.stderr, flush=True)
            records[index] = execute(run)
            report(index, records[index])
        return records
    # spawned, not forked: the parent has already imported the extension and
    # may hold its threads' locks; runs are independent, so finish order
    # does not matter (the records go back to plan order)
    context = multiprocessing.get_context("spawn")
    print("running %d runs on %d processes ..." % (total, jobs), file=sys.stderr, flush=True)
    with context.Pool(processes=min(jobs, total)) as pool:
        for index, record in pool.imap_unordered(_execute_indexed, list(enumerate(runs))):
            records[index] = record
            report(index, record)
    return records


def _execute_indexed(item):
    index, run = item
    return index, execute(run)


# ---------------------------------------------------------------- outputs


def headline(record):
    """(name, max, final) of the error the plots and the table lead with: the
    chart-free position error e_p after 3 s for a scenario with metrics (Fig. 6:
    its charts switch on and off, so a task's own error is not comparable over
    the run), otherwise the first task's error norm."""
    if record["metrics"] is not None:
        e = record["metrics"]["e_p"]
        return "e_p (max after 3 s)", e["max_after_3s"], e["final"]
    task = record["tasks"][0]
    return "‖x̃_1‖ (%s)" % task["name"], task["max_error"], task["final_error"]


def flat_row(record):
    row = {key: record[key] for key in ("scenario", "inversion", "controller", "epsilon",
                                        "damping", "duration", "completed", "stop_reason",
                                        "stopped_at", "diverged", "steps", "max_abs_tau",
                                        "max_abs_tau_time", "max_abs_dtau",
                                        "max_abs_dtau_time")}
    for task in record["tasks"]:
        for key in ("max_error", "final_error", "min_rank", "final_rank", "rank_changes",
                    "first_rank_change_time", "last_rank_change_time",
                    "closest_singular_value_to_threshold"):
            row["%s.%s" % (task["name"], key)] = task[key]
    if record["metrics"] is not None:
        for norm in METRIC_NORMS:
            for sample in METRIC_SAMPLES:
                row["%s.%s" % (norm, sample)] = record["metrics"][norm][sample]
    row["wall_seconds"] = record["wall_seconds"]
    row["run_seconds"] = record["run_seconds"]
    return row


def write_csv(records, path):
    rows = [flat_row(r) for r in records]
    columns = []
    for row in rows:  # the union, in first-seen order (the scenarios' tasks differ)
        columns += [c for c in row if c not in columns]
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=columns, restval="")
        writer.writeheader()
        for row in rows:
            # repr() of a float round-trips, so the CSV holds the JSON's numbers
            writer.writerow({k: ("" if v is None else repr(v) if isinstance(v, float) else v)
                             for k, v in row.items()})


def number(x, digits=4):
    return "–" if x is None else "%.*g" % (digits, x)


def write_table(records, study, path):
    """table.md: per scenario, a row per (epsilon, inversion)."""
    lines = ["# ε study: truncation against damping", "",
             "Written by `scripts/epsilon_study.py`%s; every number is a field of the run's "
             "record in results.json (max |τ| over joints and steps, max |Δτ| between "
             "consecutive 1 ms steps, error norms over the whole run). Wall time of the "
             "study: %.0f s." % (" --quick" if study["quick"] else "", study["wall_seconds"]),
             ""]
    for name in study["scenarios"]:
        chosen = [r for r in records if r["scenario"] == name]
        if not chosen:
            continue
        with_metrics = chosen[0]["metrics"] is not None
        tasks = [t["name"] for t in chosen[0]["tasks"]]
        lines.append("## %s (%g s)" % (name, chosen[0]["duration"]))
        lines.append("")
        header = ["ε", "inversion", "outcome", "max \\|τ\\| [N m]", "max \\|Δτ\\| [N m]"]
        if with_metrics:
            for norm in METRIC_NORMS:
                header += ["%s at 3 s" % norm, "max %s after 3 s" % norm]
        else:
            for task in tasks:
                header += ["max ‖x̃‖ %s" % task, "final ‖x̃‖ %s" % task]
        header.append("wall [s]")
        lines.append("| " + " | ".join(header) + " |")
        lines.append("|" + "---|" * len(header))
        for r in chosen:
            outcome = ("completed" if r["completed"] else "stopped %s s (%s)"
                       % (number(r["stopped_at"]), r["stop_reason"]))
            cells = [number(r["epsilon"]), inversion_label(r["inversion"],
                                                           study["fixed_damping"]),
                     outcome, number(r["max_abs_tau"]), number(r["max_abs_dtau"])]
            if with_metrics:
                for norm in METRIC_NORMS:
                    cells += [number(r["metrics"][norm]["at_3s"], 3),
                              number(r["metrics"][norm]["max_after_3s"], 3)]
            else:
                for task in r["tasks"]:
                    cells += [number(task["max_error"], 3), number(task["final_error"], 3)]
            cells.append("%.2f" % r["run_seconds"])
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines))


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")  # files only, no display
    import matplotlib.pyplot as plt

    return plt


def _series(records, scenario, inversion, value):
    chosen = sorted((r for r in records
                     if r["scenario"] == scenario and r["inversion"] == inversion),
                    key=lambda r: r["epsilon"])
    xs = [r["epsilon"] for r in chosen]
    ys = [value(r) for r in chosen]
    ys = [math.nan if y is None else y for y in ys]
    stopped = [not r["completed"] for r in chosen]
    return xs, ys, stopped


STYLES = {"truncated": ("-", "o", "C0"), "damped": ("--", "s", "C1"),
          "damped_fixed": (":", "^", "C2")}


def _lines(ax, records, study, value, scenario):
    """One line per inversion of `scenario`, log-log against ε; runs that
    stopped early crossed out (their numbers cover the run up to the stop)."""
    for inversion in study["inversions"]:
        xs, ys, stopped = _series(records, scenario, inversion, value)
        if not xs or all(math.isnan(y) for y in ys):
            continue
        line, marker, colour = STYLES[inversion]
        ax.plot(xs, ys, linestyle=line, marker=marker, color=colour, markersize=4,
                label=inversion_label(inversion, study["fixed_damping"]))
        bad = [(x, y) for x, y, s in zip(xs, ys, stopped) if s and not math.isnan(y)]
        if bad:
            ax.plot(*zip(*bad), "x", color="k", markersize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.axvline(PAPER_EPSILON, color="0.5", linewidth=0.8, linestyle="-.")
    ax.grid(True, which="both", alpha=0.3)


def _grid(plt, study, rows):
    columns = len(study["scenarios"])
    fig, axes = plt.subplots(rows, columns, figsize=(4.6 * columns, 3.6 * rows + 0.6),
                             squeeze=False)
    for ax in axes[-1]:
        ax.set_xlabel("ε (the paper's 0.05 dash-dotted)")
    return fig, axes


def plot_all(records, study, out):
    plt = _pyplot()
    written = []
    def note(scenarios):
        stopped = any(not r["completed"] for r in records if r["scenario"] in scenarios)
        return " (× = the run stopped early: its numbers up to the stop)" if stopped else ""

    # torques: a column per scenario, max |τ| above max |Δτ|
    fig, axes = _grid(plt, study, 2)
    for k, scenario in enumerate(study["scenarios"]):
        _lines(axes[0][k], records, study, lambda r: r["max_abs_tau"], scenario)
        _lines(axes[1][k], records, study, lambda r: r["max_abs_dtau"], scenario)
        bounds = {r["max_abs_tau_bound"] for r in records if r["scenario"] == scenario}
        for bound in bounds:  # where the simulator stops a run as diverged
            axes[0][k].axhline(bound, color="k", linewidth=0.6, linestyle="--")
        axes[0][k].set_title(scenario, fontsize=10)
    axes[0][0].set_ylabel("max |τ| over joints and steps [N m]")
    axes[1][0].set_ylabel("max |Δτ| between steps [N m]")
    axes[0][0].legend(fontsize=7)
    fig.suptitle("Torque against the threshold ε" + note(study["scenarios"]), fontsize=11)
    fig.tight_layout()
    written.append(os.path.join(out, "epsilon_max_tau.png"))
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)

    # tracking: the headline error's max above its final value
    fig, axes = _grid(plt, study, 2)
    for k, scenario in enumerate(study["scenarios"]):
        _lines(axes[0][k], records, study, lambda r: headline(r)[1], scenario)
        _lines(axes[1][k], records, study, lambda r: headline(r)[2], scenario)
        chosen = [r for r in records if r["scenario"] == scenario]
        if chosen:
            axes[0][k].set_title("%s: %s" % (scenario, headline(chosen[0])[0]), fontsize=10)
    axes[0][0].set_ylabel("largest error over the run")
    axes[1][0].set_ylabel("error at the end")
    axes[0][0].legend(fontsize=7)
    fig.suptitle("Tracking error against the threshold ε (m)" + note(study["scenarios"]),
                 fontsize=11)
    fig.tight_layout()
    written.append(os.path.join(out, "epsilon_tracking.png"))
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)

    # the chart-free errors of the scenarios that define them (Fig. 6)
    with_metrics = [s for s in study["scenarios"]
                    if any(r["scenario"] == s and r["metrics"] is not None for r in records)]
    if with_metrics:
        units = {"e_O": "rad", "e_p": "m", "e_q": "rad"}
        fig, axes = plt.subplots(len(with_metrics), 3, figsize=(13.8, 3.6 * len(with_metrics)
                                                                + 0.6), squeeze=False)
        for row, scenario in zip(axes, with_metrics):
            for ax, norm in zip(row, METRIC_NORMS):
                _lines(ax, records, study,
                       lambda r, n=norm: r["metrics"][n]["max_after_3s"] if r["metrics"]
                       else None, scenario)
                ax.set_title("%s: max %s after 3 s [%s]" % (scenario, norm, units[norm]),
                             fontsize=10)
                ax.set_xlabel("ε (the paper's 0.05 dash-dotted)")
        axes[0][0].legend(fontsize=7)
        fig.suptitle("Chart-free errors against ε" + note(with_metrics), fontsize=11)
        fig.tight_layout()
        written.append(os.path.join(out, "epsilon_fig6_metrics.png"))
        fig.savefig(written[-1], dpi=110)
        plt.close(fig)
    return written


def source_state():
    """The commit and a digest of the uncommitted changes to the library's
    sources, so that a results.json names the code it measured (the
    damped hierarchy in particular changes what the study shows); None
    outside a git checkout. It describes the module only if it was built after
    the last edit."""
    def git(*arguments):
        return subprocess.run(["git", "-C", str(ROOT), *arguments], capture_output=True,
                              check=True, timeout=60).stdout
    try:
        commit = git("rev-parse", "HEAD").decode().strip()
        diff = git("diff", "HEAD", "--", "include", "src", "python/src")
    except (OSError, subprocess.SubprocessError):
        return None
    return {"commit": commit,
            "uncommitted_library_changes_sha256": hashlib.sha256(diff).hexdigest()
            if diff else None}


# ---------------------------------------------------------------- main


def main(argv=None):
    args = parse_arguments(argv)
    try:
        import hitrack
    except ImportError as e:
        print("error: cannot import hitrack (%s); run with PYTHONPATH=<build>/python and "
              "the interpreter the module was built for" % e, file=sys.stderr)
        return 1
    missing = sorted({INVERSIONS[i][0] for i in args.inversions} - set(hitrack.controller_kinds()))
    if missing:
        print("error: this hitrack has no controller %s (it has %s)"
              % (", ".join(missing), ", ".join(hitrack.controller_kinds())), file=sys.stderr)
        return 1
    runs = plan(args)
    start = time.perf_counter()
    try:
        records = run_all(runs, args.jobs)
    except hitrack.ScenarioError as e:
        print("error: %s" % e, file=sys.stderr)
        return 1
    wall = time.perf_counter() - start

    study = {
        "command": " ".join(["scripts/epsilon_study.py"] + list(sys.argv[1:] if argv is None
                                                                 else argv)),
        "hitrack_version": hitrack.__version__,
        "hitrack_module": os.path.dirname(os.path.abspath(hitrack.__file__)),
        "source": source_state(),
        "quick": args.quick,
        "jobs": args.jobs,
        "scenarios": [name for name, _ in args.scenarios],
        "scenario_files": {name: os.path.relpath(path, ROOT) for name, path in args.scenarios},
        "epsilons": args.epsilons,
        "inversions": args.inversions,
        "inversion_controllers": {i: INVERSIONS[i][0] for i in args.inversions},
        "fixed_damping": args.fixed_damping,
        "wall_seconds": wall,
    }
    try:
        os.makedirs(args.out, exist_ok=True)
        written = [os.path.join(args.out, n) for n in ("results.json", "results.csv",
                                                        "table.md")]
        with open(written[0], "w", encoding="utf-8") as f:
            json.dump({"study": study, "runs": records}, f, indent=1, allow_nan=False)
            f.write("\n")
        write_csv(records, written[1])
        write_table(records, study, written[2])
        written += plot_all(records, study, args.out)
    except OSError as e:
        print("error: cannot write the results: %s" % e, file=sys.stderr)
        return 1
    stopped = [r for r in records if not r["completed"]]
    print("%d runs in %.0f s (%d stopped early)" % (len(records), wall, len(stopped)))
    for path in written:
        print("wrote", path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
