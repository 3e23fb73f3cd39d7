# As fig6.yaml (read its comments), on the Franka Emika Panda: the same motion
# around a circle of radius 0.1 m centred at (0.5, 0) at height 0.4 m.
# Fig. 6 and 7 of the paper (Section VII, second experiment) on the KUKA iiwa 14
# (n = 7): the end-effector changes its orientation, moves on a horizontal
# circle at a fixed height and the arm keeps a configuration, with the stack
#   x1 = β φ_ZYZ   x2 = φ_XYZ   x3 = s((p_x − p_x0)² + (p_y − p_y0)²)
#   x4 = b (p_x − p_x0)   x5 = p_y − p_y0   x6 = p_z   x7 = q          (m = 17)
#
# Orientation: R_d = R_y(φ_Y) with φ_Y from 0 to π/2 (0.5–2.5 s) and back
# to 0 (6.5–8.5 s). R_y(φ_Y) has ZYZ angles (0, φ_Y, 0) and XYZ angles
# (0, φ_Y, 0): φ_ZYZ is singular at the start and end (φ_Y = 0), φ_XYZ in
# between (φ_Y = π/2), so neither chart alone would do. β switches φ_ZYZ off
# for φ_Y ∈ [−0.15, 0.15] rad (the paper's margin); while it is on, φ_XYZ has
# no degrees of freedom left (rank 0) and may pass its own singularity.
# Position: on the circle of radius 0.1 m around (0.5, 0) at height 0.6 m,
# at rest at θ = 0 until t = 3 s, then counter-clockwise at 1 rad/s (reached
# after a 0.5 s smooth ramp): θ(10 s) = 6.75 rad > 2π, so b passes all four
# quadrant boundaries (π/4, 3π/4, 5π/4, 7π/4).
#
# Compatible references (footnote 3): q_d is generated from this Cartesian
# motion by hierarchical inverse kinematics (pose first, then the posture
# `seed`) and every task's reference is mapped from it, so x(q_d) = x_d for
# all 17 coordinates and e_q can converge too. The gates read the desired
# signals (the references of φ_ZYZ and of (p_x − p_x0, p_y − p_y0)), so the
# switching times come from the path alone. x3 is scaled by 1/(2r) so that its
# M-weighted singular values are those of a position task, far from ε = 0.05.
# The run starts 0.05 rad away from q_d(0) in every joint. Gains and
# integration: footnote 7 (K′ = 100, D′ = 5Λ, Euler, 1 ms, ε = 0.05).
name: fig6_panda
description: "As fig6, on the Franka Emika Panda (robots/panda.urdf)"

robot: {urdf: ../robots/panda.urdf, base: base, tip: ee, gravity: [0, 0, -9.81]}

frame_trajectories:
  ee_path:
    orientation:
      start: [[-1, 0, 0], [0, 1, 0], [0, 0, -1]]   # R_y(π): tool pointing down
      rotations:
        - {axis: [1, 0, 0], angle: -1.5707963267948966, start: 0.5, end: 2.5}
        - {axis: [1, 0, 0], angle: 1.5707963267948966, start: 6.5, end: 8.5}
    position:
      circle: {centre: [0.5, 0.0, 0.4], radius: 0.1, start_angle: 0.0, start: 3.0,
               angular_speed: 1.0, ramp: 0.5}

trajectories:
  qd:
    ik:
      path: ee_path
      frame: ee
      seed: [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785]
      duration: 10.5      # beyond the run: q_d holds its last sample after its end
      dt: 0.001
      sample_interval: 0.01
      gain: 50
      posture_gain: 5
      weighting: identity

stack:
  - name: x1_beta_zyz
    type: gated
    inner: {type: euler, frame: ee, sequence: ZYZ,
            reference_orientation: [[0, 1, 0], [1, 0, 0], [0, 0, -1]]}
    rule: {type: euler_singularity, margin: 0.15}
    source: desired
    signal_reference: {mapped: qd}
    reference: {mapped: qd}
  - name: x2_xyz
    type: euler
    frame: ee
    sequence: XYZ
    reference_orientation: [[0, 1, 0], [1, 0, 0], [0, 0, -1]]
    reference: {mapped: qd}
  - name: x3_radius
    type: circle_radius
    frame: ee
    centre: [0.5, 0.0]
    unit_gradient_radius: 0.1
    reference: {mapped: qd}
  - name: x4_b_px
    type: gated
    inner: {type: circle_x, frame: ee, centre: [0.5, 0.0]}
    rule: {type: circle_quadrant}
    source: desired
    signal_task: {type: circle_xy, frame: ee, centre: [0.5, 0.0]}
    signal_reference: {mapped: qd}
    reference: {mapped: qd}
  - name: x5_py
    type: circle_y
    frame: ee
    centre: [0.5, 0.0]
    reference: {mapped: qd}
  - name: x6_pz
    type: position
    frame: ee
    components: [z]
    reference: {mapped: qd}
  - name: x7_q
    type: joint
    reference: {trajectory: qd}

controller: {name: hierarchical, law: decoupled, svd_threshold: 0.05}

initial:
  q: {trajectory: qd, offset: [0.05, -0.05, 0.05, -0.05, 0.05, -0.05, 0.05]}

simulation:
  duration: 10.0
  dt: 0.001
  integrator: euler
  plant: model

metrics: {frame: ee, path: ee_path, posture_task: x7_q}
