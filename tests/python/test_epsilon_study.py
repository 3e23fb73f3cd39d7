"""scripts/epsilon_study.py (the SVD threshold against damping) in --quick mode.

The study runs as a user runs it, as a subprocess of this interpreter, into a
temporary folder removed afterwards. The checks are of what its numbers must
satisfy by their definitions: every requested run is there once, the CSV and
the table hold the JSON's numbers, a row equals a direct Scenario.run with the
same settings, two configurations that are the same controller give the same
row, a truncation threshold that no singular value of the run lies near
cannot change the run, and the singular configuration the study is about is
met in every Fig. 4 run.

Not asserted: that a truncation threshold far below 0.05 costs Fig. 4 (c)
more torque than 0.05 (the paper's reason for ε). The full study shows it at
ε = 1e-4 (4.8e4 N m against 233 N m) and 1e-3 ... 0.03, but not at
2e-4 ... 5e-4 (21 N m, no spike): the outcome near the stretched pose depends
on ε erratically (docs/epsilon.md), so no single comparison follows from the
definitions.

Run with the module on the path: PYTHONPATH=build/python python3 -m pytest tests/python
"""

import csv
import json
import os
import subprocess
import sys
import tempfile
from itertools import combinations
from pathlib import Path

import numpy as np
import pytest

import hitrack

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "epsilon_study.py"
QUICK_EPSILONS = [1e-4, 0.05, 0.2]
SCENARIOS = ["fig4c", "fig4d", "fig6"]
INVERSIONS = ["truncated", "damped", "damped_fixed"]
# what differs between two runs of the same computation
TIMINGS = ("wall_seconds", "run_seconds")


def run_study(out, *arguments):
    env = dict(os.environ, MPLBACKEND="Agg")
    # the script (and its spawned workers) must import this hitrack
    package_parent = os.path.dirname(os.path.dirname(os.path.abspath(hitrack.__file__)))
    env["PYTHONPATH"] = os.pathsep.join(p for p in (package_parent, env.get("PYTHONPATH")) if p)
    return subprocess.run([sys.executable, str(SCRIPT), "--out", str(out), *arguments],
                          env=env, capture_output=True, text=True, timeout=600, check=False)


@pytest.fixture(scope="module")
def quick():
    """The --quick study on two processes: (folder, completed process, results.json)."""
    with tempfile.TemporaryDirectory(prefix="epsilon_study_") as folder:
        out = Path(folder) / "out"
        completed = run_study(out, "--quick", "--jobs", "2")
        assert completed.returncode == 0, completed.stdout + completed.stderr
        with open(out / "results.json", encoding="utf-8") as f:
            yield out, completed, json.load(f)


def find(results, scenario, inversion, epsilon):
    (record,) = [r for r in results["runs"] if (r["scenario"], r["inversion"], r["epsilon"])
                 == (scenario, inversion, epsilon)]
    return record


def without_timings(record, *also):
    return {k: v for k, v in record.items() if k not in TIMINGS + also}


def test_every_requested_run_is_there_once(quick):
    _, completed, results = quick
    study = results["study"]
    assert study["quick"] and study["epsilons"] == QUICK_EPSILONS
    assert study["scenarios"] == SCENARIOS and study["inversions"] == INVERSIONS
    keys = [(r["scenario"], r["inversion"], r["epsilon"]) for r in results["runs"]]
    expected = [(s, i, e) for s in SCENARIOS for e in QUICK_EPSILONS for i in INVERSIONS]
    assert keys == expected  # each once, in the documented order
    # the inversions' settings: truncation has no damping, damped uses ε
    for r in results["runs"]:
        assert r["controller"] == {"truncated": "hierarchical"}.get(r["inversion"],
                                                                     "hierarchical_damped")
        assert r["damping"] == {"truncated": None, "damped": r["epsilon"],
                                "damped_fixed": 0.05}[r["inversion"]]
    # a progress line per finished run, counting down to none left
    lines = [line for line in completed.stderr.splitlines() if line.endswith(" left")]
    assert len(lines) == len(expected)
    assert lines[-1].endswith("; 0 left")


def test_outcomes_follow_their_definitions(quick):
    _, _, results = quick
    for r in results["runs"]:
        label = "%s %s %g" % (r["scenario"], r["inversion"], r["epsilon"])
        assert r["duration"] == 3.5, label  # --quick shortens every run
        if r["completed"]:
            # steps 0 ... duration/dt at dt = 1 ms
            assert r["stop_reason"] is None and r["steps"] == 3501, label
        else:
            assert r["stop_reason"] and 0.0 <= r["stopped_at"] <= r["duration"], label
            assert r["steps"] <= 3501, label
        # |τ_k − τ_{k−1}| ≤ |τ_k| + |τ_{k−1}|
        assert 0.0 <= r["max_abs_dtau"] <= 2.0 * r["max_abs_tau"], label
        assert 0.0 <= r["max_abs_tau_time"] <= r["duration"], label
        # the chart-free errors only where the scenario defines them (Fig. 6)
        assert (r["metrics"] is not None) == (r["scenario"] == "fig6"), label
        for task in r["tasks"]:
            if task["max_error"] is not None and task["final_error"] is not None:
                assert task["final_error"] <= task["max_error"], label
            # the log's rank changes and the summary's count tell the same
            changed = task["first_rank_change_time"] is not None
            assert changed == (task["rank_changes"] > 0), (label, task["name"])
            if changed:
                assert 0.0 < task["first_rank_change_time"] <= task["last_rank_change_time"]
                assert (task["rank_changes"] > 1) == (task["first_rank_change_time"]
                                                      < task["last_rank_change_time"])


@pytest.mark.parametrize("scenario, inversion, epsilon, controller, damping", [
    ("fig4d", "truncated", 0.05, "hierarchical", None),         # the paper's ε
    ("fig4c", "damped", 1e-4, "hierarchical_damped", 1e-4),     # λ_max = ε
    ("fig4d", "damped_fixed", 0.2, "hierarchical_damped", 0.05),
])
def test_a_row_is_a_direct_scenario_run(quick, scenario, inversion, epsilon, controller,
                                        damping):
    """A row is what Scenario.run gives with the same settings."""
    _, _, results = quick
    record = find(results, scenario, inversion, epsilon)
    loaded = hitrack.load_scenario(str(ROOT / "scenarios" / (scenario + ".yaml")))
    settings = loaded.controller_settings
    settings.svd_threshold = epsilon
    if damping is not None:
        settings.damping = damping
    loaded.controller_settings = settings
    simulation = loaded.simulation
    simulation.duration = record["duration"]
    loaded.simulation = simulation
    direct = loaded.run(controller=controller, log=True)
    assert direct.completed == record["completed"]
    assert direct.steps == record["steps"]
    assert abs(direct.max_abs_tau - record["max_abs_tau"]) <= 1e-12
    tau = direct.log["tau"]
    if direct.completed:  # (a stopping step's τ is logged but not applied)
        assert abs(np.abs(np.diff(tau, axis=0)).max() - record["max_abs_dtau"]) <= 1e-12
        assert np.abs(tau).max() == pytest.approx(record["max_abs_tau"], abs=1e-12)
    for mine, theirs in zip(record["tasks"], direct.summary["tasks"]):
        assert mine["name"] == theirs["name"]
        assert mine["max_error"] == theirs["max_error"]
        assert mine["final_error"] == theirs["final_error"]
        assert mine["min_rank"] == theirs["min_rank"]


def test_the_same_controller_gives_the_same_row(quick):
    """At ε = 0.05 the two damping variants are one configuration
    (λ_max = ε = 0.05), so their rows agree bit for bit."""
    _, _, results = quick
    for scenario in SCENARIOS:
        a = find(results, scenario, "damped", 0.05)
        b = find(results, scenario, "damped_fixed", 0.05)
        assert a["damping"] == b["damping"] == 0.05
        assert without_timings(a, "inversion") == without_timings(b, "inversion"), scenario


def test_a_threshold_no_singular_value_lies_near_changes_nothing(quick):
    """Truncation compares each singular value with ε and nothing else: if no
    singular value of the run at ε_a lies in (ε_a, ε_b], the run at ε_b takes
    the same decision at every step and is the same run. The run's closest
    singular value to ε_a (summary, per task: the smallest retained and the
    largest discarded one) bounds the gap."""
    _, _, results = quick
    qualifying = 0
    for scenario in SCENARIOS:
        for low, high in combinations(QUICK_EPSILONS, 2):
            a = find(results, scenario, "truncated", low)
            b = find(results, scenario, "truncated", high)
            closest = [t["closest_singular_value_to_threshold"] for t in a["tasks"]
                       if t["closest_singular_value_to_threshold"] is not None]
            if min(abs(s - low) for s in closest) <= high - low:
                continue
            qualifying += 1
            assert without_timings(a, "epsilon") == without_timings(b, "epsilon"), \
                (scenario, low, high)
    # Fig. 6 at least: its singular values are exactly 0 (gated or redundant
    # charts) or above 0.25 over the whole run (x3 is scaled to a position
    # task's), beyond every quick ε
    assert qualifying >= 1


def test_every_fig4_run_meets_the_singular_configuration(quick):
    """What the study is about has to happen: q_d stretches the arm (q_2 = 0,
    where the position task's smallest singular value is 0) and the arm
    follows it closely enough that the truncated J-bar_1 R^-1 loses a
    direction at every ε of the quick study (a scenario edited away from the
    singular pose would leave every comparison of the study vacuous). The
    damped hierarchy counts its damped directions in its rank, so there the
    loss shows only at σ = 0 and is not required."""
    _, _, results = quick
    for r in results["runs"]:
        if r["scenario"] in ("fig4c", "fig4d") and r["inversion"] == "truncated":
            position = r["tasks"][0]
            assert position["name"] == "ee_position"
            # (with ε = 0.2 the direction is still dropped at the end of the
            # 3.5 s quick run: the final rank is not required)
            assert position["min_rank"] == 1 and position["rank_changes"] >= 1, r["epsilon"]


def test_csv_and_table_hold_the_json_numbers(quick):
    out, completed, results = quick
    with open(out / "results.csv", newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(results["runs"])
    for row, r in zip(rows, results["runs"]):
        assert (row["scenario"], row["inversion"], float(row["epsilon"])) == \
            (r["scenario"], r["inversion"], r["epsilon"])
        for key in ("max_abs_tau", "max_abs_dtau", "max_abs_tau_time"):
            assert float(row[key]) == r[key], key  # written with repr(): exact
        assert row["completed"] == str(r["completed"])
        for task in r["tasks"]:
            for key in ("max_error", "final_error"):
                value = row["%s.%s" % (task["name"], key)]
                assert (float(value) if value else None) == task[key]
        if r["metrics"] is not None:
            assert float(row["e_p.max_after_3s"]) == r["metrics"]["e_p"]["max_after_3s"]

    # table.md: a section per scenario, a row per run in the JSON's order,
    # its max |τ| to four digits
    sections, current = {}, None
    for line in (out / "table.md").read_text(encoding="utf-8").splitlines():
        if line.startswith("## "):
            current = sections.setdefault(line[3:].split()[0], [])
        elif current is not None and line.startswith("| ") and not line.startswith("| ε"):
            current.append([c.strip() for c in line.strip("|").split(" | ")])
    assert list(sections) == SCENARIOS
    for scenario in SCENARIOS:
        records = [r for r in results["runs"] if r["scenario"] == scenario]
        assert len(sections[scenario]) == len(records)
        for cells, r in zip(sections[scenario], records):
            assert cells[0] == "%.4g" % r["epsilon"]
            assert cells[3] == "%.4g" % r["max_abs_tau"]
            if r["completed"]:
                assert cells[2] == "completed"
            else:
                assert cells[2].startswith("stopped") and r["stop_reason"] in cells[2]

    for name in ("epsilon_max_tau.png", "epsilon_tracking.png", "epsilon_fig6_metrics.png"):
        path = out / name
        with open(path, "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n", name
        assert "wrote %s" % path in completed.stdout


def test_one_process_gives_the_rows_of_two(quick):
    _, _, results = quick
    with tempfile.TemporaryDirectory(prefix="epsilon_study_") as folder:
        completed = run_study(Path(folder), "--quick", "--scenarios", "fig4d",
                              "--inversions", "truncated,damped")
        assert completed.returncode == 0, completed.stdout + completed.stderr
        with open(Path(folder) / "results.json", encoding="utf-8") as f:
            serial = json.load(f)
    assert len(serial["runs"]) == 2 * len(QUICK_EPSILONS)
    for r in serial["runs"]:
        parallel = find(results, r["scenario"], r["inversion"], r["epsilon"])
        assert without_timings(r) == without_timings(parallel)


@pytest.mark.parametrize("arguments, message", [
    (["--jobs", "0"], "--jobs expects a whole number >= 1, got 0"),
    (["--jobs", "two"], "--jobs expects a whole number >= 1, got 'two'"),
    (["--epsilons", "0.05,-1"], "--epsilons expects a finite number > 0, got '-1'"),
    (["--epsilons", "0.05,,0.1"], "--epsilons expects comma-separated numbers"),
    (["--epsilons", "0.05,0.05"], "--epsilons lists a value twice"),
    (["--inversions", "truncated,tikhonov"], "--inversions: unknown 'tikhonov'"),
    (["--scenarios", "fig5"], "--scenarios: no scenario file"),
    (["--fixed-damping", "nan"], "--fixed-damping expects a finite number > 0, got 'nan'"),
])
def test_bad_arguments_are_named(arguments, message):
    with tempfile.TemporaryDirectory(prefix="epsilon_study_") as folder:
        completed = run_study(Path(folder) / "out", *arguments)
        assert completed.returncode == 2
        assert message in completed.stderr
        assert not (Path(folder) / "out").exists()  # nothing run, nothing written


def test_an_output_folder_that_is_a_file_is_named():
    with tempfile.NamedTemporaryFile(prefix="epsilon_study_") as f:
        completed = run_study(f.name, "--quick")
        assert completed.returncode == 2
        assert "--out %s exists and is not a folder" % f.name in completed.stderr
