"""The Python examples (examples/python/) run as a user runs them.

Each example runs as a subprocess of this interpreter with --out in a fresh
folder; the test checks that it exits 0, that its PNG files exist and are not
empty, and one outcome of the paper's figure from the JSON it writes.

Run with the module on the path: PYTHONPATH=build/python python3 -m pytest tests/python
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import hitrack

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "python"


def run_example(name, out, *arguments):
    """Runs examples/python/<name> with --out `out`; returns its stdout."""
    env = dict(os.environ, MPLBACKEND="Agg")
    # the example (and its sweep's worker processes) must import this hitrack;
    # the package folder as imported, not resolved (see test_sweep.py)
    package_parent = os.path.dirname(os.path.dirname(os.path.abspath(hitrack.__file__)))
    env["PYTHONPATH"] = os.pathsep.join(p for p in (package_parent, env.get("PYTHONPATH")) if p)
    completed = subprocess.run([sys.executable, str(EXAMPLES / name), "--out", str(out),
                                *arguments], env=env, capture_output=True, text=True,
                               timeout=300, check=False)
    assert completed.returncode == 0, completed.stdout + completed.stderr
    return completed.stdout


def check_pngs(out, stdout, names):
    for name in names:
        path = out / name
        assert path.is_file() and path.stat().st_size > 0, name
        with open(path, "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n", name
        assert "wrote %s" % path in stdout  # it says what it wrote


def test_fig4(tmp_path):
    stdout = run_example("fig4.py", tmp_path)
    check_pngs(tmp_path, stdout, ["fig4_paths.png", "fig4_errors.png"])
    runs = json.loads((tmp_path / "fig4.json").read_text())
    b, c, d = runs["b"], runs["c"], runs["d"]
    # (b) [13] stops where q_d reaches the stretched pose (t = 2 s), just before
    assert not b["completed"] and b["stop_reason"] == "singular"
    assert 1.8 < b["stopped_at"] <= 2.0
    # (d) tracks the whole trajectory: the initial error (0.025 m) has decayed
    # through the singular passage to below 1e-3 m at the end
    assert d["completed"] and d["final_error"] < 1e-3
    assert d["min_rank_task1"] == 1  # it did pass the singular configuration
    # (c) drifts: after the singular instant the Cartesian error is orders of
    # magnitude above (d)'s, and the arm ends on the other elbow branch
    # (q2 < 0 while q2,d = 1.2)
    assert c["completed"]
    assert c["max_error_after_singular_instant"] > 1e-2
    assert c["max_error_after_singular_instant"] > 100 * d["max_error_after_singular_instant"]
    assert c["q_final"][1] < -1.0
    # the arm built from the Python constructors is the scenario file's
    summary = hitrack.load_scenario(str(ROOT / "scenarios" / "fig4d.yaml")).run(log=False).summary
    assert d["final_error"] == summary["tasks"][0]["final_error"]
    assert d["max_abs_tau"] == summary["max_abs_tau"]


def test_fig6_7(tmp_path):
    stdout = run_example("fig6_7.py", tmp_path)
    check_pngs(tmp_path, stdout, ["fig6_charts.png", "fig6_gates_ranks.png", "fig7_errors.png"])
    numbers = json.loads((tmp_path / "fig6_7.json").read_text())
    assert numbers["completed"]
    # beta switches phi_ZYZ off and on again around phi_Y = 0 (twice); b
    # passes all four quadrant boundaries of Fig. 5 (theta reaches 6.75 rad)
    assert numbers["gate_switches"] == {"x1_beta_zyz": 2, "x4_b_px": 4}
    for name, errors in numbers["errors"].items():
        # the errors computed from result.log are the run's own metrics
        for sample in ("at_1s", "at_3s", "final"):
            assert errors[sample] == pytest.approx(numbers["summary_metrics"][name][sample],
                                                   rel=1e-9, abs=1e-15), (name, sample)
        # Fig. 7: every error norm converges; by 3 s (the window the paper
        # shows) it is two orders of magnitude below its initial value
        assert errors["at_3s"] < 1e-2 * errors["initial"], name


def test_sweep_fig4d(tmp_path):
    stdout = run_example("sweep_fig4d.py", tmp_path, "--offsets", "8")
    check_pngs(tmp_path, stdout, ["sweep_fig4d_errors.png"])
    assert (tmp_path / "sweep_fig4d.csv").stat().st_size > 0
    digest = json.loads((tmp_path / "sweep_fig4d.json").read_text())
    assert digest["runs"] == 24 and digest["completed"] == 24
    # from every start and for every epsilon the largest error is the initial
    # one (to 1e-6 relative): the singular passage adds none
    assert digest["max_over_initial_error"] <= 1.0 + 1e-6
    for epsilon, outcome in digest["per_threshold"].items():
        assert outcome["max_final_error"] < 1e-3, epsilon
        assert outcome["min_rank_changes"] >= 2, epsilon  # into the singularity and out
