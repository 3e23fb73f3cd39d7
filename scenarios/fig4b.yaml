# Fig. 4 (b) of the paper: the controller of [13] (Dietrich and Ott), which
# inverts the extended Jacobian, with the end-effector position x1 = (x, y) as
# the only task (m = n = 2). It stops when the arm reaches the stretched
# (singular) configuration, where the inverse does not exist.
#
# Robot, q_d(t), gains and integration as in fig4d.yaml (see there).
name: fig4b
description: "Controller of [13]: extended Jacobian inverted, Cartesian position only (m = n = 2)"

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

controller:
  name: dietrich_ott
  law: decoupled       # (20), with the inverse of [13] in place of the WMPI

initial:
  q: {trajectory: qd, offset: [0.05, -0.05]}   # q0 = q_d(0) + (0.05, -0.05)
  qd: [0.0, 0.0]

simulation:
  duration: 5.5
  dt: 0.001
  integrator: euler
  plant: model
