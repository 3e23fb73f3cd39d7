# Fig. 6 with a joint limit that the pose cannot honour (not an experiment of
# the paper): the stack of fig6.yaml with a bound task on top,
#   x0 = q4 ≥ −1.5 rad   (joint A4, the elbow; the URDF allows ±2.094)
# The elbow angle sets the distance from shoulder to wrist, which the pose of
# the tool fixes: no self-motion can keep the pose with A4 held, and the
# reference of fig6 bends A4 below −1.5 rad from t ≈ 4.8 s to 7.3 s (down
# to −1.77 rad at t ≈ 6.2 s). The bound has the higher priority: it holds, and the pose
# tasks below it degrade (strict priority) until the path comes back within
# reach. The bound row switches on when A4, braked at
# 5 rad/s², would pass −1.5 + 0.02 rad, and off when the rest of the stack
# pulls A4 back (bound_task.hpp). With `enabled: false` on the bound task the
# run is fig6 itself, with the margin to the tightened limit still reported
# (summary.json: bounds.q4_limit.min_margin).
# The plant is the controller's model (it has no joint limits of its own).
name: fig6_joint_limits_infeasible
description: "Fig. 6 with joint A4 bounded below at -1.5 rad: the pose is out of reach while the path needs more elbow (m = 18)"

robot: {urdf: ../robots/iiwa14.urdf, base: base, tip: ee, gravity: [0, 0, -9.81]}

frame_trajectories:
  ee_path:
    orientation:
      start: [[-1, 0, 0], [0, 1, 0], [0, 0, -1]]   # R_y(π): tool pointing down
      rotations:
        - {axis: [1, 0, 0], angle: -1.5707963267948966, start: 0.5, end: 2.5}
        - {axis: [1, 0, 0], angle: 1.5707963267948966, start: 6.5, end: 8.5}
    position:
      circle: {centre: [0.6, 0.0, 0.45], radius: 0.1, start_angle: 0.0, start: 3.0,
               angular_speed: 1.0, ramp: 0.5}

trajectories:
  qd:
    ik:
      path: ee_path
      frame: ee
      seed: [0.0, 0.67, 0.0, -1.46, 0.0, 1.0, 0.0]
      duration: 10.5      # beyond the run: q_d holds its last sample after its end
      dt: 0.001
      sample_interval: 0.01
      gain: 50
      posture_gain: 5
      weighting: identity

stack:
  - name: q4_limit
    type: joint_limits
    joints: [3]
    lower: [-1.5]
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
    centre: [0.6, 0.0]
    unit_gradient_radius: 0.1
    reference: {mapped: qd}
  - name: x4_b_px
    type: gated
    inner: {type: circle_x, frame: ee, centre: [0.6, 0.0]}
    rule: {type: circle_quadrant}
    source: desired
    signal_task: {type: circle_xy, frame: ee, centre: [0.6, 0.0]}
    signal_reference: {mapped: qd}
    reference: {mapped: qd}
  - name: x5_py
    type: circle_y
    frame: ee
    centre: [0.6, 0.0]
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
