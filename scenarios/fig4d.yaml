# Fig. 4 (d) of the paper: the proposed controller with the end-effector
# position x1 = (x, y) first and the joint coordinates x2 = q as a backup task
# (m = 4 > n = 2). The joint task takes over the radial direction the
# Cartesian task loses at the stretched configuration, so the whole trajectory
# is tracked.
#
# The arm: planar, 2 DoF, in the horizontal plane (no gravity in the plane).
# q_d(t): quintic segments in joint space keeping q1 + q2/2 = 0.5 rad, so the
# end-effector moves along a straight ray from the base (equal link lengths):
# out to the fully stretched (singular) configuration at t = 2 s, a dwell, and
# back. Both tasks' references are derived from the same q_d, which makes them
# compatible (Section III-B, footnote 3). Gains and integration: footnote 7.
name: fig4d
description: "Proposed controller, Cartesian position then joint coordinates (m = 4)"

robot:
  planar:
    gravity: 0.0
    links:
      - {length: 0.5, mass: 3.0, com: 0.25, inertia: 0.0625}
      - {length: 0.5, mass: 2.0, com: 0.25, inertia: 0.041666666666666664}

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
  plant: model
