"""The type stubs (python/hitrack/_hitrack.pyi) match the module: mypy's
stubtest compares every name, signature and property of the stub with the
built module, and mypy type-checks a script written against the stubs."""

import os
import pathlib
import subprocess
import sys

import hitrack

# not resolved: in the build tree the .py files are links to the sources
PACKAGE_DIR = pathlib.Path(hitrack.__file__).parent
USAGE = """
import numpy as np
import hitrack

arm = hitrack.PlanarArm([hitrack.PlanarLink(0.5, 3.0), hitrack.PlanarLink(0.5, 2.0)])
task = hitrack.PositionTask("p", arm, "ee", [0, 1])
entry = hitrack.StackEntry(task, hitrack.ConstantReference(np.array([0.5, 0.5])))
controller = hitrack.make_hierarchical_tracker(arm, [entry], hitrack.ControllerSettings())
tau, status = controller.step(0.0, np.zeros(2), np.zeros(2))
out = np.zeros(2)
ok: bool = hitrack.usable(controller.step_into(0.0, [0.1, 0.2], [0.0, 0.0], out))
rank: int = controller.diagnostics.total_rank
M = arm.inertia
gains = hitrack.TaskGains.defaults(2)
scale: float = hitrack.CircleRadiusTask.unit_gradient_scale(0.1)
"""


def run_stubtest():
    # stubtest's own module path: the package as built (PYTHONPATH), and the
    # stubs beside it
    env = dict(os.environ, PYTHONPATH=str(PACKAGE_DIR.parent), MYPYPATH=str(PACKAGE_DIR.parent))
    return subprocess.run([sys.executable, "-m", "mypy.stubtest", "--concise", "hitrack._hitrack"],
                          capture_output=True, text=True, env=env, cwd=PACKAGE_DIR.parent)


def test_stubs_match_the_module():
    result = run_stubtest()
    problems = [line for line in result.stdout.splitlines()
                # pybind11's classes have the metaclass pybind11_type, which a
                # stub cannot name: the only difference stubtest may report
                if line.strip() and "metaclass differs" not in line
                and not line.startswith("Found ")]
    assert not problems, "\n".join(problems)
    assert "error: not checking stubs" not in result.stdout + result.stderr


def test_a_script_type_checks_against_the_stubs(tmp_path):
    script = tmp_path / "usage.py"
    script.write_text(USAGE)
    env = dict(os.environ, MYPYPATH=str(PACKAGE_DIR.parent))
    result = subprocess.run(
        [sys.executable, "-m", "mypy", "--no-incremental", "--cache-dir", str(tmp_path / "cache"),
         "--ignore-missing-imports", "--follow-imports=silent", str(script)],
        capture_output=True, text=True, env=env, cwd=tmp_path)
    assert result.returncode == 0, result.stdout + result.stderr
