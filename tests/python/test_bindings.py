"""The Python module against the C++ core: the paper's stacks built in Python
give the scenario runs' torques bit for bit, the in-place step writes into the
caller's array without growing memory, model quantities satisfy independent
closed forms, a Python reference drives a run, and bad input raises."""

import gc
import os
import pathlib
import subprocess
import weakref

import numpy as np
import pytest

import hitrack
from conftest import fig4d_arm, fig4d_controller, fig6_controller


def replay(controller, log):
    """tau of `controller` at every (t, q, qd) of a recorded run."""
    tau = np.empty_like(log["tau"])
    for k, t in enumerate(log["t"]):
        status = controller.step_into(float(t), log["q"][k], log["qd"][k], tau[k])
        assert hitrack.usable(status), (t, status)
    return tau


# ---------------------------------------------------------------- the paper's stacks

def test_fig4d_stack_built_in_python_gives_the_scenario_torques_bit_for_bit(root):
    run = hitrack.load_scenario(str(root / "scenarios/fig4d.yaml")).run()
    assert run.completed and run.steps == 5501
    controller, _ = fig4d_controller()
    tau = replay(controller, run.log)
    assert np.array_equal(tau, run.log["tau"]), np.abs(tau - run.log["tau"]).max()
    # the singular instant of Fig. 4 (d) is in the run: x1 loses rank 1 there
    assert run.log["ranks"][:, 0].min() == 1


def test_every_baseline_built_in_python_gives_the_scenario_torques_bit_for_bit(root):
    scenario = hitrack.load_scenario(str(root / "scenarios/fig4d.yaml"))
    assert hitrack.controller_kinds() == ["hierarchical", "dietrich_ott", "hierarchical_damped",
                                          "nullspace_dls", "soft_weighted"]
    laws = {"hierarchical_damped": "decoupled", "nullspace_dls": "nullspace_projection",
            "soft_weighted": "weighted_tasks"}
    for name, law in laws.items():
        run = scenario.run(controller=name)
        assert run.completed, name
        controller, _ = fig4d_controller(name)
        assert controller.name == name and controller.law_name == law
        tau = replay(controller, run.log)
        assert np.array_equal(tau, run.log["tau"]), (name, np.abs(tau - run.log["tau"]).max())
    settings = hitrack.ControllerSettings(damping=0.02, task_weights=[1.0, 0.5],
                                          regularization=1e-6)
    assert (settings.damping, settings.task_weights, settings.regularization) == (
        0.02, [1.0, 0.5], 1e-6)


def test_compare_from_python_gives_the_tables_numbers(root, tmp_path):
    scenario = hitrack.load_scenario(str(root / "scenarios/fig4d.yaml"))
    table = hitrack.compare(scenario, ["hierarchical", "soft_weighted"], out=str(tmp_path))
    assert [c["name"] for c in table["controllers"]] == ["hierarchical", "soft_weighted"]
    for entry in table["controllers"]:
        # the same numbers as a plain run of that controller
        run = scenario.run(controller=entry["name"], log=False)
        assert entry["completed"] == run.completed
        assert entry["max_abs_tau"] == run.max_abs_tau
        assert entry["tasks"][0]["final_error"] == run.summary["tasks"][0]["final_error"]
    strict, soft = (c["tasks"][0]["leakage"] for c in table["controllers"])
    assert strict["max_full_rank"] <= 1e-9 and soft["max_full_rank"] > 1.0
    assert (tmp_path / "comparison.json").exists() and (tmp_path / "comparison.md").exists()
    with pytest.raises(hitrack.ScenarioError, match="dietrich_ott"):
        hitrack.compare(scenario, ["dietrich_ott"])


def test_fig6_stack_built_in_python_gives_the_scenario_torques_bit_for_bit(root):
    run = hitrack.load_scenario(str(root / "scenarios/fig6.yaml")).run()
    assert run.completed and run.steps == 10001
    controller, _ = fig6_controller(root)
    tau = replay(controller, run.log)
    assert np.array_equal(tau, run.log["tau"]), np.abs(tau - run.log["tau"]).max()
    # both gates switched in the run (beta around the ZYZ singularity, b at the
    # quadrant boundaries), so the replay went through every chart change
    gate = run.log["gate"]
    assert set(np.unique(gate[:, 0])) == {0.0, 1.0}
    assert set(np.unique(gate[:, 3])) == {0.0, 1.0}
    assert np.isnan(gate[:, 1]).all()


def test_a_run_log_matches_the_cli_log_columns(root):
    run = hitrack.load_scenario(str(root / "scenarios/fig4d.yaml")).run(log_every=100)
    frame = run.log_frame()
    assert list(frame.columns[:7]) == ["t", "q1", "q2", "qd1", "qd2", "tau1", "tau2"]
    assert "task1.rank" in frame.columns and "task2.xd2" in frame.columns
    # every 100th step and the last one
    assert len(frame) == 5500 // 100 + 1
    assert frame["t"].iloc[-1] == pytest.approx(5.5)
    assert set(frame["status"]) <= {"ok", "degraded"}
    summary = run.summary
    assert summary["scenario"] == "fig4d" and summary["completed"] is True
    assert summary["tasks"][0]["final_error"] == pytest.approx(
        np.linalg.norm(run.log["error"][-1, :2]), rel=1e-12)


# ---------------------------------------------------------------- in-place step

def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_step_into_writes_into_the_callers_array_and_memory_does_not_grow():
    controller, qd_ref = fig4d_controller()
    q = np.array([0.0, 1.0])
    qd = np.zeros(2)
    tau = np.zeros(2)
    view = tau[:]  # a second view of the same memory
    status = controller.step_into(0.0, q, qd, tau)
    assert status == hitrack.StepStatus.ok
    assert np.shares_memory(view, tau) and np.array_equal(view, tau)
    expected, status2 = controller.step(0.0, q, qd)
    assert status2 == status and np.array_equal(expected, tau) and not np.shares_memory(expected, tau)

    def steps(count, into):
        for k in range(count):
            t = 1e-3 * (k % 5000)
            if into:
                controller.step_into(t, q, qd, tau)
            else:
                controller.step(t, q, qd)

    steps(10_000, True)  # warm up: every buffer and cache sized
    steps(10_000, False)
    gc.collect()
    before = rss_bytes()
    steps(100_000, True)
    steps(100_000, False)
    gc.collect()
    grown = rss_bytes() - before
    # 10^5 steps each: a leak of one 16-byte tau per step would be 1.6 MB
    assert grown < 512 * 1024, grown


# ---------------------------------------------------------------- models

def planar_inertia_closed_form(q, l1, m1, m2, c1, c2, i1, i2):
    """M(q) of a two-link planar arm (textbook closed form, e.g. Siciliano et
    al., Robotics, eq. 7.82)."""
    c = np.cos(q[1])
    m11 = i1 + i2 + m1 * c1**2 + m2 * (l1**2 + c2**2 + 2 * l1 * c2 * c)
    m12 = i2 + m2 * (c2**2 + l1 * c2 * c)
    return np.array([[m11, m12], [m12, i2 + m2 * c2**2]])


def test_planar_inertia_matches_the_closed_form():
    arm = fig4d_arm()
    rng = np.random.default_rng(4)
    for _ in range(5):
        q = rng.uniform(-np.pi, np.pi, 2)
        arm.update(q, rng.normal(size=2))
        expected = planar_inertia_closed_form(q, 0.5, 3.0, 2.0, 0.25, 0.25, 0.0625,
                                              0.041666666666666664)
        np.testing.assert_allclose(arm.inertia, expected, rtol=0, atol=1e-13)


@pytest.mark.parametrize("backend", ["native", "kdl"])
def test_urdf_model_quantities_satisfy_their_identities(root, backend):
    cls = hitrack.NativeModel if backend == "native" else hitrack.KdlModel
    model = cls(str(root / "robots/iiwa14.urdf"), "base", "ee")
    assert model.backend == backend and model.dof == 7
    ee = model.find_frame("ee")
    model.request_frame(ee)
    rng = np.random.default_rng(7)
    q, qd = rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7)
    model.update(q, qd)
    M, C, J = model.inertia.copy(), model.coriolis.copy(), model.frame(ee).jacobian.copy()
    Jdot = model.frame(ee).jacobian_dot.copy()
    assert np.allclose(M, M.T, atol=1e-12) and np.linalg.eigvalsh(M).min() > 0
    h = 1e-6  # central differences along q(t) = q + t qd
    model.update(q + h * qd, qd)
    M_plus, J_plus, p_plus = model.inertia.copy(), model.frame(ee).jacobian.copy(), model.frame(ee).position.copy()
    model.update(q - h * qd, qd)
    M_minus, J_minus, p_minus = model.inertia.copy(), model.frame(ee).jacobian.copy(), model.frame(ee).position.copy()
    # Mdot = C + C^T (the passivity property the hierarchy uses), Jdot, J qdot
    np.testing.assert_allclose((M_plus - M_minus) / (2 * h), C + C.T, atol=1e-6)
    np.testing.assert_allclose((J_plus - J_minus) / (2 * h), Jdot, atol=1e-6)
    np.testing.assert_allclose((p_plus - p_minus) / (2 * h), J[:3] @ qd, atol=1e-7)


def test_native_and_kdl_models_agree(root):
    urdf = str(root / "robots/iiwa14.urdf")
    native, kdl = hitrack.NativeModel(urdf, "base", "ee"), hitrack.KdlModel(urdf, "base", "ee")
    q, qd = np.linspace(-1, 1, 7), np.linspace(0.5, -0.5, 7)
    for model in (native, kdl):
        model.request_frame(model.find_frame("ee"))
        model.update(q, qd)
    for name in ("inertia", "coriolis", "gravity"):
        np.testing.assert_allclose(getattr(native, name), getattr(kdl, name), atol=1e-10)
    f_native, f_kdl = native.frame(native.find_frame("ee")), kdl.frame(kdl.find_frame("ee"))
    np.testing.assert_allclose(f_native.pose, f_kdl.pose, atol=1e-12)
    np.testing.assert_allclose(f_native.jacobian_dot, f_kdl.jacobian_dot, atol=1e-10)


def test_model_views_are_read_only_and_follow_the_model():
    arm = fig4d_arm()
    arm.update(np.zeros(2), np.zeros(2))
    M = arm.inertia
    assert not M.flags.writeable
    with pytest.raises(ValueError):
        M[0, 0] = 1.0
    before = M[0, 1]
    arm.update(np.array([0.0, 1.0]), np.zeros(2))
    assert M[0, 1] != before  # a view: the next update shows through


# ---------------------------------------------------------------- the hierarchy for analysis

def test_hierarchy_analysis_satisfies_the_papers_identities():
    arm = fig4d_arm()
    position = hitrack.PositionTask("p", arm, "ee", [0, 1])
    joints = hitrack.JointTask("q", arm)
    q, qd = np.array([0.3, 1.1]), np.array([0.2, -0.4])
    a = hitrack.analyze_hierarchy(arm, [position, joints], q, qd, svd_threshold=0.05)
    M = arm.inertia.copy()
    J1 = position.jacobian.copy()
    np.testing.assert_allclose(a.projectors[0], np.eye(2), atol=1e-15)  # P_0 = R⁻¹ E R
    np.testing.assert_allclose(a.jbar[0], J1, atol=1e-12)  # J̄_1 = J_1 P_0  (5)
    # Λ_1 = (J_1 M⁻¹ J_1ᵀ)⁻¹ for a task of full rank: the operational-space inertia
    np.testing.assert_allclose(a.Lambda[0], np.linalg.inv(J1 @ np.linalg.solve(M, J1.T)), rtol=1e-10)
    # the position task takes both DoF: P_1 = 0 and the joint task has rank 0 (Prop. 3)
    np.testing.assert_allclose(a.projectors[1], 0, atol=1e-12)
    assert a.ranks == [2, 0] and a.total_rank == 2
    # J̄_1 J̄_1⁺ = E (Pi block), J̄_1⁺ is M-weighted: J̄⁺ = M⁻¹J̄ᵀ(J̄M⁻¹J̄ᵀ)⁻¹  (2)
    np.testing.assert_allclose(a.jbar[0] @ a.jbar_pinv[0], np.eye(2), atol=1e-12)
    np.testing.assert_allclose(a.jbar_pinv[0], np.linalg.solve(M, J1.T) @ a.Lambda[0], rtol=1e-10)


def test_truncated_pinv_drops_singular_values_at_or_below_epsilon():
    B = np.diag([2.0, 0.05, 0.01])
    pinv, rank, sigma, _ = hitrack.truncated_pinv(B, 0.05)
    assert rank == 1  # σ = ε is dropped (σ ≤ ε, README)
    np.testing.assert_allclose(pinv, np.diag([0.5, 0.0, 0.0]), atol=1e-15)
    np.testing.assert_allclose(sigma, [2.0, 0.05, 0.01])
    B_dot = np.diag([1.0, 0.0, 0.0])
    _, _, _, pinv_dot = hitrack.truncated_pinv(B, 0.05, B_dot)
    np.testing.assert_allclose(pinv_dot, np.diag([-0.25, 0, 0]), atol=1e-15)  # d(1/σ) = -σ̇/σ²


# ---------------------------------------------------------------- Python references

class Sine(hitrack.Reference):
    """q_d = a + b sin(w t) on every joint: a reference written in Python."""

    def __init__(self, dim, calls):
        super().__init__(dim)
        self.a, self.b, self.w = np.array([0.2, 1.0])[:dim], 0.3, 2.0
        self.calls = calls

    def evaluate(self, t):
        self.calls.append(t)
        s, c = np.sin(self.w * t), np.cos(self.w * t)
        ones = np.ones(self.dim)
        return self.a + self.b * s * ones, self.b * self.w * c * ones, -self.b * self.w**2 * s * ones


def test_a_python_reference_drives_a_run_and_is_kept_alive_by_the_controller():
    arm = fig4d_arm()
    calls = []
    reference = Sine(2, calls)
    alive = weakref.ref(reference)
    task = hitrack.JointTask("joints", arm)
    controller = hitrack.make_hierarchical_tracker(arm, [hitrack.StackEntry(task, reference)])
    del reference
    gc.collect()
    assert alive() is not None  # held by the controller, not by a Python name
    plant = hitrack.ModelPlant(arm, hitrack.Integrator.Euler)
    plant.reset(np.array([0.25, 0.95]), np.zeros(2))
    result = hitrack.simulate(controller, plant, hitrack.SimulationSettings(dt=1e-3, duration=3.0))
    assert result.completed and result.steps == 3001
    assert len(calls) == 3001 and calls[-1] == pytest.approx(3.0)
    # closed loop (21): the error decays with K' = 100 (time constant 10 ms) and
    # D' = 5Λ; after 3 s only the Euler discretisation's lag remains
    final = result.log["error"][-1]
    assert np.abs(final).max() < 1e-3, final
    assert np.abs(result.log["error"][0]).max() == pytest.approx(0.05)
    del controller
    gc.collect()
    assert alive() is None  # released with the controller


def test_a_python_reference_of_the_wrong_size_raises():
    class Bad(hitrack.Reference):
        def __init__(self):
            super().__init__(2)

        def evaluate(self, t):
            return np.zeros(3), np.zeros(2), np.zeros(2)

    arm = fig4d_arm()
    controller = hitrack.make_hierarchical_tracker(
        arm, [hitrack.StackEntry(hitrack.JointTask("q", arm), Bad())])
    with pytest.raises(ValueError, match="x_d of size 3, expected 2"):
        controller.step(0.0, np.zeros(2), np.zeros(2))


# ---------------------------------------------------------------- errors

def test_scenario_errors_carry_the_cli_message(root, tmp_path):
    text = (root / "scenarios/fig4d.yaml").read_text().replace(
        "gains: {stiffness: 100, damping_factor: 5}", "gains: {stifness: 100, damping_factor: 5}", 1)
    bad = tmp_path / "typo.yaml"
    bad.write_text(text)
    with pytest.raises(hitrack.ScenarioError) as caught:
        hitrack.load_scenario(str(bad))
    error = caught.value
    assert isinstance(error, ValueError)
    assert error.file == str(bad) and error.key_path == "stack[0].gains.stifness"
    assert "unknown key" in error.message or "stifness" in error.message
    assert str(error) == f"{bad}: stack[0].gains.stifness: {error.message}"
    cli = os.environ.get("HITRACK_CLI", str(root / "build/hitrack"))
    if not pathlib.Path(cli).exists():
        pytest.skip("the command-line tool is not built")
    out = subprocess.run([cli, "run", str(bad), "--out", str(tmp_path / "out")],
                         capture_output=True, text=True)
    assert out.returncode != 0 and str(error) in out.stderr


def test_bad_arrays_raise_and_other_dtypes_convert():
    controller, _ = fig4d_controller()
    q, qd = np.array([0.0, 1.0]), np.zeros(2)
    tau_float, _ = controller.step(0.0, q, qd)
    with pytest.raises(ValueError, match="q has 3 entries, expected 2"):
        controller.step(0.0, np.zeros(3), qd)
    with pytest.raises(ValueError, match="qd has 1 entries"):
        controller.step(0.0, q, np.zeros(1))
    with pytest.raises(TypeError):
        controller.step(0.0, np.zeros((2, 2)), qd)
    with pytest.raises(TypeError):
        controller.step(0.0, "q", qd)
    # integer and float32 inputs convert (a copy); the result is that of float64
    tau_int, _ = controller.step(0.0, np.array([0, 1]), np.array([0, 0]))
    np.testing.assert_array_equal(tau_int, tau_float)
    tau_f32, _ = controller.step(0.0, q.astype(np.float32), qd.astype(np.float32))
    np.testing.assert_array_equal(tau_f32, tau_float)  # 0 and 1 are exact in float32
    # the output array of step_into is never converted: it must be float64, contiguous, size n
    for out in (np.zeros(2, dtype=np.float32), np.zeros(4)[::2], [0.0, 0.0]):
        with pytest.raises(TypeError):
            controller.step_into(0.0, q, qd, out)
    with pytest.raises(ValueError, match="tau has 3 entries"):
        controller.step_into(0.0, q, qd, np.zeros(3))
    # non-finite input is a status, not an exception
    tau, status = controller.step(0.0, np.array([np.nan, 1.0]), qd)
    assert status == hitrack.StepStatus.non_finite_input and np.isfinite(tau).all()


def test_setup_errors_raise_with_the_library_messages():
    arm = fig4d_arm()
    with pytest.raises(ValueError, match="unknown frame|frame"):
        hitrack.PositionTask("p", arm, "no_such_frame")
    with pytest.raises(ValueError):
        hitrack.JointTask("q", arm, [0, 0])
    with pytest.raises(ValueError, match="q has 1 entries"):
        arm.update(np.zeros(1), np.zeros(2))
    task = hitrack.JointTask("q", arm)
    with pytest.raises(ValueError):  # a stiffness that is not 2x2
        hitrack.make_hierarchical_tracker(
            arm, [hitrack.StackEntry(task, hitrack.ConstantReference(np.zeros(2)),
                                     hitrack.TaskGains(np.eye(3)))])
    with pytest.raises(ValueError):  # [13] needs m = n
        hitrack.make_inverse_tracker(
            arm, [hitrack.StackEntry(hitrack.JointTask("q1", arm, [0]),
                                     hitrack.ConstantReference(np.zeros(1)))])
    with pytest.raises(IndexError):
        arm.frame(99)


def test_progress_is_reported_and_an_exception_in_it_stops_the_run(root):
    scenario = hitrack.load_scenario(str(root / "scenarios/fig4d.yaml"))
    fractions = []
    result = scenario.run(progress=fractions.append, log=False)
    assert result.completed and result.log is None and fractions[-1] == 1.0

    def stop(fraction):
        raise RuntimeError("stopped by the user")

    with pytest.raises(RuntimeError, match="stopped by the user"):
        scenario.run(progress=stop)  # the final report at least is made
    # the scenario stays usable
    assert scenario.run(log=False).completed


def test_the_readme_example_runs_and_tracks(root, capsys):
    readme = (root / "README.md").read_text()
    block = readme.split("## From Python", 1)[1].split("```python\n", 1)[1].split("```", 1)[0]
    exec(compile(block, "README.md", "exec"), {})
    completed, error = capsys.readouterr().out.split()
    # 2 s after q_d comes to rest, with K' = 100, D' = 5Λ (footnote 7)
    assert completed == "True" and float(error) < 1e-3


def test_a_joint_limit_holds_in_a_python_loop_and_between_step_calls_work(root):
    # iiwa: tool position mapped from a posture that takes A3 to 0.8 rad; a
    # bound at 0.3 rad on top; torque scaling; gains and a task switched
    # between steps
    model = hitrack.NativeModel(str(root / "robots/iiwa14.urdf"), "base", "ee")
    q0 = np.array([0.0, 0.67, 0.0, -1.46, 0.0, 1.0, 0.0])
    q1 = q0.copy()
    q1[2] = 0.8
    qref = hitrack.WaypointTrajectory([0.0, 1.5, 3.0], [q0, q1, q0])
    limit = hitrack.BoundTask.joint_limits("a3", model, [2], upper=np.array([0.3]))
    tip = hitrack.PositionTask("tip", model, "ee", [0, 1, 2])
    posture = hitrack.JointTask("q", model)
    with pytest.raises(ValueError, match="own reference"):
        hitrack.StackEntry(limit, qref)
    stack = [hitrack.StackEntry(limit),
             hitrack.StackEntry(tip, hitrack.TaskMappedReference(model, tip, qref)),
             hitrack.StackEntry(posture, qref)]
    settings = hitrack.ControllerSettings(torque_limit_mode=hitrack.TorqueLimitMode.scale,
                                          torque_limits=np.full(7, 60.0))
    controller = hitrack.make_hierarchical_tracker(model, stack, settings)
    np.testing.assert_array_equal(controller.torque_limits, np.full(7, 60.0))
    soft = hitrack.TaskGains.defaults(7)
    soft.stiffness = 50.0 * np.eye(7)
    assert controller.set_gains(2, soft) == hitrack.UpdateStatus.ok
    assert controller.set_gains(2, hitrack.TaskGains.defaults(3)) == hitrack.UpdateStatus.wrong_size
    plant = hitrack.ModelPlant(model)
    plant.reset(q0, np.zeros(7))
    largest_margin_loss, largest_tau, bound_steps, scaled_steps = 0.0, 0.0, 0, 0
    for k in range(3001):
        if k == 1000:
            assert controller.set_enabled(1, False) == hitrack.UpdateStatus.ok
        if k == 1100:
            controller.set_enabled(1, True)
        tau, status = controller.step(k * 1e-3, plant.q, plant.qd)
        assert hitrack.usable(status)
        largest_margin_loss = max(largest_margin_loss, plant.q[2] - 0.3)
        largest_tau = max(largest_tau, np.abs(tau).max())
        bound_steps += controller.diagnostics.free_motion_evaluated
        scaled_steps += controller.diagnostics.torque_limit.first_scaled_level >= 0
        plant.step(tau, 1e-3)
    assert largest_margin_loss <= 0.0  # q3 never passed 0.3 rad
    assert largest_tau <= 60.0 + 1e-9
    assert bound_steps > 0
    assert scaled_steps > 0  # the limits were met by scaling, not by clipping
    held = controller.stack[0].task
    assert held.activations >= 1 and held.releases >= 1 and held.min_margin >= 0.0


def test_a_payload_changes_the_inertia_and_clears_exactly(root):
    model = hitrack.NativeModel(str(root / "robots/iiwa14.urdf"), "base", "ee")
    q, qd = np.full(7, 0.3), np.full(7, 0.2)
    model.update(q, qd)
    nominal = model.inertia.copy()
    payload = hitrack.Payload(2.0, np.array([0.0, 0.0, 0.05]), 1e-3 * np.eye(3))
    assert model.set_payload(model.find_frame("ee"), payload) == hitrack.PayloadStatus.ok
    model.update(q, qd)
    assert np.abs(model.inertia - nominal).max() > 1e-3
    bad = hitrack.Payload(-1.0)
    assert model.set_payload(model.find_frame("ee"), bad) == hitrack.PayloadStatus.invalid_mass
    model.clear_payload()
    model.update(q, qd)
    np.testing.assert_array_equal(model.inertia, nominal)
