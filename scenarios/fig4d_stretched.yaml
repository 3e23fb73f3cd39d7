# Fig. 4, second set (d): the situation of the paper's statement that
# "the trajectory cannot be completed when the robot is asked to move in a
# direction which is in the null space of the Jacobian". The arm starts at rest
# exactly in the stretched configuration q = (0.5, 0), and q_d(t) leaves it
# after 0.5 s along the ray q1 + q2/2 = 0.5, i.e. radially inwards: the one
# direction the stretched arm's Jacobian cannot produce. The tip is asked to
# move 0.175 m (from radius 1.0 m to 2 * 0.5 * cos(0.6) = 0.825 m) in 2 s.
#
# (d) The proposed controller with the joint coordinates as a backup task
# (m = 4): the freedom the Cartesian task cannot use goes to the joint task,
# whose reference (the same q_d) folds the elbow, the arm leaves the
# singularity and the whole trajectory is tracked.
#
# Robot, gains and integration as in fig4d.yaml (footnote 7).
name: fig4d_stretched
description: "Proposed, Cartesian position then joint coordinates, from the stretched configuration: tracks"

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
  - name: joints
    type: joint
    reference: {trajectory: qd}
    gains: {stiffness: 100, damping_factor: 5}

controller:
  name: hierarchical
  law: decoupled
  svd_threshold: 0.05

initial:
  q: [0.5, 0.0]   # exactly stretched, exactly at q_d(0)
  qd: [0.0, 0.0]

simulation:
  duration: 3.5
  dt: 0.001
  integrator: euler
  plant: model
