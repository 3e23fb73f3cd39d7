# The runs of `hitrack demo`, in order. Each writes DIR/<name>/ (log.csv,
# summary.json, plots); DIR/index.html lays the runs of one figure out side by
# side. Keys: file (relative to this folder), name (default: file stem),
# title, figure, panel, expect_completed (optional), note (optional).
runs:
  - file: fig4b.yaml
    title: "[13]: Cartesian position only (m = n = 2)"
    figure: "4"
    panel: "b"
    expect_completed: false
    note: "The extended Jacobian is inverted: the run stops at the stretched configuration."
  - file: fig4c.yaml
    title: "Proposed: Cartesian position only (m = n = 2)"
    figure: "4"
    panel: "c"
    note: "The truncated WMPI passes the singular configuration with bounded torque; the radial direction is lost while stretched: the arm coasts onto the other elbow branch, leaves the path and is caught again with a torque spike."
  - file: fig4d.yaml
    title: "Proposed: Cartesian position, then joint coordinates (m = 4)"
    figure: "4"
    panel: "d"
    expect_completed: true
    note: "The joint task is the backup coordinates: the whole trajectory is tracked."
  - file: fig4d_mujoco.yaml
    title: "Proposed, as (d), on the URDF model with MuJoCo as the plant"
    figure: "4"
    panel: "d'"
    expect_completed: true
    note: "The controller's model comes from robots/planar2r.urdf through KDL; the plant is MuJoCo loading the same URDF."
  - file: fig4b_stretched.yaml
    title: "[13] from the stretched configuration, the reference leaving radially"
    figure: "4, second set"
    panel: "b"
    expect_completed: false
    note: "The extended Jacobian is singular at the start: the baseline cannot take a single step."
  - file: fig4c_stretched.yaml
    title: "Proposed, Cartesian position only, from the stretched configuration"
    figure: "4, second set"
    panel: "c"
    expect_completed: true
    note: "The reference asks for the one direction the truncation drops: no torque acts, the arm stays stretched and the error grows to the whole 0.175 m (the paper's 'cannot be completed')."
  - file: fig4d_stretched.yaml
    title: "Proposed, Cartesian position then joint coordinates, from the stretched configuration"
    figure: "4, second set"
    panel: "d"
    expect_completed: true
    note: "The joint task receives the freedom the Cartesian task cannot use, folds the elbow, and the whole trajectory is tracked."
  - file: fig6.yaml
    title: "Proposed: orientation through two Euler charts, circle through four charts, posture (iiwa 14, m = 17)"
    figure: "6/7"
    panel: "model"
    expect_completed: true
    note: "q_d from hierarchical IK, every reference mapped from it: e_O, e_p and e_q fall below 1e-3 by t = 3 s and stay there through every β and b switch."
  - file: fig6_mujoco.yaml
    title: "As fig6, with MuJoCo (same URDF) as the plant"
    figure: "6/7"
    panel: "mujoco"
    expect_completed: true
  - file: fig6_panda.yaml
    title: "As fig6, on the Franka Emika Panda"
    figure: "6/7"
    panel: "panda"
    expect_completed: true
  - file: fig6_joint_limits.yaml
    title: "Beyond the paper: fig6 with joint A3 bounded at 0.5 rad (a bound task on top, m = 18)"
    figure: "limits"
    panel: "A3 held"
    expect_completed: true
    note: "The reference takes A3 to 0.78 rad. The bound row switches on at t = 1.6 s and holds A3 at its stop point, 0.48 rad. The pose keeps its accuracy through the one redundant degree of freedom, and the posture gives way. The torque changes by 0.012 N m at the switches (bounds.png)."
  - file: fig6_joint_limits_infeasible.yaml
    title: "Beyond the paper: fig6 with joint A4 bounded at -1.5 rad, which the pose cannot honour"
    figure: "limits"
    panel: "A4 held"
    expect_completed: true
    note: "Strict priority: the bound holds, and the position, lower in the stack, is off by up to 0.23 m while the path needs more elbow. The orientation stays accurate."

# Comparisons (`hitrack compare`), each into DIR/compare/<name>/: one run per
# controller, the table (comparison.md) and the overlaid plots. Keys: file,
# name (default: file stem), controllers (names make_controller() accepts),
# title, note (optional), leakage (optional, default true), leakage_every
# (optional: measure the priority leakage at every N-th step only).
compare:
  - file: fig4d.yaml
    controllers: [hierarchical, hierarchical_damped, nullspace_dls, soft_weighted]
    title: "Fig. 4 (d), Cartesian position then joint coordinates: four controllers"
    note: "Leakage: how much the Cartesian task's acceleration changes when the joint task's reference is offset by 0.1 rad. The strict hierarchies give exactly the same command while the Cartesian task has full rank; near the stretched configuration (1.6-2.9 s) they hand the lost direction to the joint task, by design. The damped hierarchy under law (20) spikes as it enters the damping band (docs/baselines.md); soft priorities leak everywhere."
  - file: fig6.yaml
    controllers: [hierarchical, hierarchical_damped, nullspace_dls, soft_weighted]
    title: "Fig. 6, seven levels on the iiwa 14: four controllers"
    note: "Per level, the change of its acceleration when every level below it asks for x_d + 0.1: round-off for a strict priority wherever the levels above have full rank."
