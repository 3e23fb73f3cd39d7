# Fig. 4, second set (b): the situation of the paper's statement that
# "the trajectory cannot be completed when the robot is asked to move in a
# direction which is in the null space of the Jacobian". The arm starts at rest
# exactly in the stretched configuration q = (0.5, 0), and q_d(t) leaves it
# after 0.5 s along the ray q1 + q2/2 = 0.5, i.e. radially inwards: the one
# direction the stretched arm's Jacobian cannot produce. The tip is asked to
# move 0.175 m (from radius 1.0 m to 2 * 0.5 * cos(0.6) = 0.825 m) in 2 s.
#
# (b) The controller of [13] inverts the extended Jacobian, which is singular
# at the start: it cannot take a single step (status singular at t = 0).
#
# Robot, gains and integration as in fig4d.yaml (footnote 7).
name: fig4b_stretched
description: "Controller of [13] from the stretched configuration: cannot start"

robot:
  planar:
    gravity: 0.0
    links:
      - {length: 0.5, mass: 3.0, com: 0.25, inertia: 0.0625}
      - {length: 0.5, mass: 2.0, com: 0.25, inertia: 0.041666666666666664}

trajectories:
  qd:
    times: [0.0, 0.5, 2.5, 3.5]
    waypoints:
      - [0.5, 0.0]    # fully stretched, at rest: the singular configuration
      - [0.5, 0.0]
      - [-0.1, 1.2]   # inwards along the ray q1 + q2/2 = 0.5: the radial direction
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
  law: decoupled

initial:
  q: [0.5, 0.0]   # exactly stretched, exactly at q_d(0)
  qd: [0.0, 0.0]

simulation:
  duration: 3.5
  dt: 0.001
  integrator: euler
  plant: model
