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
