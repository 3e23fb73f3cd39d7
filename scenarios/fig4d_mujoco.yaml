# Fig. 4 (d) with an independent plant: the same stack, gains and q_d(t) as
# fig4d.yaml, but the controller's model is the project's URDF of the arm
# (robots/planar2r.urdf, read through urdfdom by the default, native backend;
# `backend: kdl` under robot selects Orocos KDL instead) and the simulated
# robot is MuJoCo loading the same URDF. The outcome must be the same: the
# whole trajectory tracked, final Cartesian error below 1e-3 m.
name: fig4d_mujoco
description: "Proposed controller, Cartesian position then joint coordinates (m = 4); URDF model, MuJoCo plant"

robot:
  urdf: ../robots/planar2r.urdf
  base: base
  tip: ee
  gravity: [0.0, 0.0, -9.81]   # along the joint axes: no torque in the horizontal plane
trajectories:
  qd:
    times: [0.0, 2.0, 2.5, 4.5, 5.5]
    waypoints:
      - [-0.1, 1.2]   # q1 = 0.5 - 0.6
      - [0.5, 0.0]    # fully stretched: the singular configuration
      - [0.5, 0.0]    # dwell
      - [-0.1, 1.2]   # back
      - [-0.1, 1.2]

stack:
  - name: ee_position
    type: position
    frame: ee
    components: [x, y]
    reference: {mapped: qd}
    gains: {stiffness: 100, damping_factor: 5}   # K' = 100 E, D' = 5 Lambda
  - name: joints
    type: joint
    reference: {trajectory: qd}
    gains: {stiffness: 100, damping_factor: 5}

controller:
  name: hierarchical
  law: decoupled       # (20)
  svd_threshold: 0.05  # epsilon

initial:
  q: {trajectory: qd, offset: [0.05, -0.05]}   # q0 = q_d(0) + (0.05, -0.05)
  qd: [0.0, 0.0]

simulation:
  duration: 5.5
  dt: 0.001
  integrator: euler
  plant: mujoco
