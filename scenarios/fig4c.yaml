# Fig. 4 (c) of the paper: the proposed controller with the end-effector
# position x1 = (x, y) as the only task (m = n = 2). The truncated weighted
# pseudoinverse passes the stretched (singular) configuration with bounded
# torque, but afterwards the reference moves purely along the lost (radial)
# direction, which this task alone cannot command. In this simulation the
# dropped direction is also undamped: the arm coasts through the stretched
# pose onto the other elbow branch, leaves the path (errors two orders of
# magnitude above fig4d's), is caught again with a torque spike when the
# singular value climbs back over the threshold, and ends on the mirrored
# configuration (q2 < 0 while q2,d > 0). The paper's (c) shows the arm unable
# to follow the path; here it follows it late, on the wrong branch.
#
# Robot, q_d(t), gains and integration as in fig4d.yaml (see there).
name: fig4c
description: "Proposed controller, Cartesian position only (m = n = 2)"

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
