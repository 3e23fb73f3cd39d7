"""Shared fixtures of the Python tests: the repository root and the stacks of
Fig. 4 (d) and Fig. 6 built through the Python constructors."""

import pathlib

import numpy as np
import pytest

import hitrack

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root():
    return ROOT


def fig4d_arm():
    """The planar arm of scenarios/fig4d.yaml (horizontal plane, no gravity)."""
    links = [
        hitrack.PlanarLink(length=0.5, mass=3.0, com_x=0.25, com_y=0.0, inertia_zz=0.0625),
        hitrack.PlanarLink(length=0.5, mass=2.0, com_x=0.25, com_y=0.0,
                           inertia_zz=0.041666666666666664),
    ]
    return hitrack.PlanarArm(links, gravity=0.0)


def fig4d_controller(name="hierarchical"):
    """Fig. 4 (d): x1 = (x, y) of the end effector, then x2 = q, both mapped
    from one q_d (compatible references, footnote 3); K' = 100 E, D' = 5 Lambda;
    the proposed controller or another of hitrack.controller_kinds()."""
    arm = fig4d_arm()
    qd = hitrack.WaypointTrajectory(
        [0.0, 2.0, 2.5, 4.5, 5.5],
        [np.array(w) for w in ([-0.1, 1.2], [0.5, 0.0], [0.5, 0.0], [-0.1, 1.2], [-0.1, 1.2])])
    position = hitrack.PositionTask("ee_position", arm, "ee", [0, 1])
    joints = hitrack.JointTask("joints", arm)
    mapped = hitrack.MappedJointTrajectory(arm, qd)
    gains = hitrack.TaskGains(100.0 * np.eye(2), None, 5.0)
    stack = [
        hitrack.StackEntry(position, hitrack.TaskMappedReference(mapped, arm, position), gains),
        hitrack.StackEntry(joints, qd, gains),
    ]
    settings = hitrack.ControllerSettings(law=hitrack.ControlLaw.Decoupled, svd_threshold=0.05)
    return hitrack.make_controller(name, arm, stack, settings), qd


def fig6_controller(root):
    """Figs. 6-7 (scenarios/fig6.yaml): the iiwa 14 with the stack
    x1 = beta phi_ZYZ, x2 = phi_XYZ, x3 = s|d|^2, x4 = b(p_x - p_x0),
    x5 = p_y - p_y0, x6 = p_z, x7 = q, every reference mapped from the q_d that
    hierarchical IK makes of the end-effector path."""
    model = hitrack.NativeModel(str(root / "robots/iiwa14.urdf"), "base", "ee",
                                np.array([0.0, 0.0, -9.81]))
    half_pi = 1.5707963267948966
    path = hitrack.FrameTrajectory(
        np.array([[-1.0, 0, 0], [0, 1, 0], [0, 0, -1]]),
        [hitrack.AxisRotation([1.0, 0, 0], -half_pi, 0.5, 2.5),
         hitrack.AxisRotation([1.0, 0, 0], half_pi, 6.5, 8.5)],
        hitrack.CirclePath(centre=[0.6, 0.0, 0.45], radius=0.1, start_angle=0.0, start=3.0,
                           angular_speed=1.0, ramp=0.5))
    ik = hitrack.IkTrajectorySettings()
    ik.duration, ik.dt, ik.sample_interval = 10.5, 0.001, 0.01
    ik.gain, ik.posture_gain, ik.inertia_weighted = 50.0, 5.0, False
    seed = np.array([0.0, 0.67, 0.0, -1.46, 0.0, 1.0, 0.0])
    qd = hitrack.generate_ik_trajectory(model, "ee", path, seed, seed, ik).trajectory
    mapped = hitrack.MappedJointTrajectory(model, qd)

    def mapped_from_qd(task):
        return hitrack.TaskMappedReference(mapped, model, task)

    R0 = np.array([[0.0, 1, 0], [1, 0, 0], [0, 0, -1]])
    centre = np.array([0.6, 0.0])
    zyz = hitrack.EulerTask("zyz", model, "ee", hitrack.EulerSequence.ZYZ, R0)
    zyz_reference = mapped_from_qd(zyz)  # the gate's signal and the task's reference
    x1 = hitrack.GatedTask("x1_beta_zyz", zyz,
                           hitrack.EulerSingularityGate(hitrack.EulerSequence.ZYZ, 0.15),
                           hitrack.GateSource.desired, zyz_reference)
    x2 = hitrack.EulerTask("x2_xyz", model, "ee", hitrack.EulerSequence.XYZ, R0)
    x3 = hitrack.CircleRadiusTask("x3_radius", model, "ee", centre,
                                  hitrack.CircleRadiusTask.unit_gradient_scale(0.1))
    px = hitrack.CircleCoordinateTask("px", model, "ee", centre, [0])
    pxy = hitrack.CircleCoordinateTask("pxy", model, "ee", centre, [0, 1])
    x4 = hitrack.GatedTask("x4_b_px", px, hitrack.CircleQuadrantGate(), hitrack.GateSource.desired,
                           mapped_from_qd(pxy))  # the gate reads (p_x, p_y) of q_d
    x5 = hitrack.CircleCoordinateTask("x5_py", model, "ee", centre, [1])
    x6 = hitrack.PositionTask("x6_pz", model, "ee", [2])
    x7 = hitrack.JointTask("x7_q", model)
    stack = [
        hitrack.StackEntry(x1, zyz_reference),
        hitrack.StackEntry(x2, mapped_from_qd(x2)),
        hitrack.StackEntry(x3, mapped_from_qd(x3)),
        hitrack.StackEntry(x4, mapped_from_qd(px)),
        hitrack.StackEntry(x5, mapped_from_qd(x5)),
        hitrack.StackEntry(x6, mapped_from_qd(x6)),
        hitrack.StackEntry(x7, qd),
    ]
    return hitrack.make_hierarchical_tracker(model, stack, hitrack.ControllerSettings()), qd
