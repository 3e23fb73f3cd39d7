#!/usr/bin/env python3
"""Development helper: write a sample replay.json (and replay.html) for one scenario.

This is NOT the production writer. `hitrack run` writes replay.json into every
run folder and `hitrack view RUN_DIR` assembles replay.html; this script only
produces the same format ("hitrack-replay-1", see docs/replay.md) from the
Python module, so that the viewer in web/ can be developed and tested without
the command-line tool:

    PYTHONPATH=build/python /usr/bin/python3 web/tools/make_sample.py \
        scenarios/fig6.yaml OUT_DIR [--bundle web/dist/viewer.js] [--log-every 10]

writes OUT_DIR/replay.json and OUT_DIR/replay.html (web/replay.html.in with the
JSON and the bundle substituted; build the bundle first with
`node web/build.mjs`).

The checks (end-effector poses at a few sample times) are computed here by
hitrack's C++ model from the logged q, never by the page, so that the browser
test compares the page's kinematics against an independent computation.
"""

import argparse
import json
import math
import os
import re
import sys

import numpy as np
import yaml

import hitrack

HERE = os.path.dirname(os.path.abspath(__file__))
WEB = os.path.dirname(HERE)


def planar_urdf(links):
    """URDF text for a planar arm given by the scenario's link list.

    The frames match hitrack::PlanarArm: a revolute z joint at the origin of
    each link frame, x along the link, and a fixed joint to `ee` at the tip.
    Visuals are cylinders lying along x (a URDF cylinder's axis is z, hence
    the rpy) plus a small disc at each joint.
    """
    parts = ['<robot name="planar%dr">' % len(links),
             '  <material name="link"><color rgba="0.25 0.45 0.75 1"/></material>',
             '  <material name="joint"><color rgba="0.2 0.2 0.25 1"/></material>',
             '  <link name="base"><visual><geometry><cylinder radius="0.06" length="0.04"/>'
             '</geometry><material name="joint"/></visual></link>']
    parent = "base"
    offset = 0.0
    for i, link in enumerate(links, start=1):
        length = float(link["length"])
        parts.append(
            '  <joint name="joint%d" type="continuous"><parent link="%s"/><child link="link%d"/>'
            '<origin xyz="%r 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>' % (i, parent, i, offset))
        parts.append(
            '  <link name="link%d">'
            '<visual><origin xyz="%r 0 0" rpy="0 1.5707963267948966 0"/>'
            '<geometry><cylinder radius="0.025" length="%r"/></geometry><material name="link"/></visual>'
            '<visual><geometry><cylinder radius="0.04" length="0.05"/></geometry>'
            '<material name="joint"/></visual></link>' % (i, length / 2, length))
        parent = "link%d" % i
        offset = length
    parts.append('  <joint name="ee_joint" type="fixed"><parent link="%s"/><child link="ee"/>'
                 '<origin xyz="%r 0 0" rpy="0 0 0"/></joint>' % (parent, offset))
    parts.append('  <link name="ee"/>')
    parts.append('</robot>')
    return "\n".join(parts) + "\n"


def robot_description(scenario_path, doc):
    """(urdf text, base link, tip link) of the scenario's robot."""
    robot = doc["robot"]
    if "planar" in robot:
        return planar_urdf(robot["planar"]["links"]), "base", "ee"
    urdf_path = os.path.join(os.path.dirname(os.path.abspath(scenario_path)), robot["urdf"])
    with open(urdf_path) as f:
        return f.read(), robot.get("base", "base"), robot.get("tip", "ee")


def finite_or_none(values):
    return [None if not math.isfinite(v) else float(v) for v in values]


def crossings(t, values, kind, task, label_of):
    """Events where an integer-valued signal changes between two samples."""
    events = []
    for k in range(1, len(t)):
        if values[k] != values[k - 1]:
            a, b = int(values[k - 1]), int(values[k])
            events.append({"t": float(t[k]), "kind": kind, "task": task, "from": a, "to": b,
                           "label": label_of(a, b)})
    return events


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenario")
    parser.add_argument("out_dir")
    parser.add_argument("--bundle", default=os.path.join(WEB, "dist", "viewer.js"))
    parser.add_argument("--template", default=os.path.join(WEB, "replay.html.in"))
    parser.add_argument("--log-every", type=int, default=10,
                        help="log every k-th control step (default 10: 100 Hz at dt = 1 ms)")
    parser.add_argument("--checks", type=int, default=6, help="number of pose checks")
    args = parser.parse_args()

    scenario = hitrack.load_scenario(args.scenario)
    result = scenario.run(log_every=args.log_every)
    log = result.log
    t = np.asarray(log["t"])
    q = np.asarray(log["q"])
    n_samples = len(t)

    with open(args.scenario) as f:
        doc = yaml.safe_load(f)
    urdf, base, tip = robot_description(args.scenario, doc)
    yaml_types = [entry.get("type") for entry in doc.get("stack", [])]
    model = scenario.model.clone()
    tip_index = model.find_frame(tip)
    model.request_frame(tip_index)

    def pose(qk):
        model.update_kinematics(qk, np.zeros_like(qk))
        return np.array(model.frame(tip_index).pose, copy=True)

    ee = np.array([pose(qk)[:3, 3] for qk in q])

    # The desired joint trajectory, where the scenario has one (a joint task's
    # or the q_d every reference is mapped from); its tip is the desired path.
    q_desired = ee_desired = None
    trajectories = scenario.joint_trajectories
    if trajectories:
        qd_ref = trajectories["qd"] if "qd" in trajectories else next(iter(trajectories.values()))
        if qd_ref.dim == q.shape[1]:
            q_desired = np.array([np.asarray(qd_ref.evaluate(float(tk))[0]) for tk in t])
            ee_desired = np.array([pose(qk)[:3, 3] for qk in q_desired])

    names = list(log["task_names"])
    dims = list(log["task_dims"])
    ranks = np.asarray(log["ranks"])
    gates = np.asarray(log["gate"])
    errors = np.asarray(log["error_norm"])
    tasks, events = [], []
    for i, (name, dim) in enumerate(zip(names, dims)):
        gated = bool(np.isfinite(gates[:, i]).any())
        tasks.append({"name": name, "type": yaml_types[i] if i < len(yaml_types) else None,
                      "dim": int(dim), "error": finite_or_none(errors[:, i]),
                      "rank": [int(r) for r in ranks[:, i]],
                      "gate": finite_or_none(gates[:, i]) if gated else None})
        events += crossings(t, ranks[:, i], "rank", name,
                            lambda a, b, name=name: "%s: rank %d -> %d" % (name, a, b))
        if gated:
            on = (np.nan_to_num(gates[:, i]) > 0.5).astype(int)
            events += crossings(t, on, "gate", name,
                                lambda a, b, name=name: "%s: gate %s" % (name, "on" if b else "off"))
    if result.stopped_at is not None:
        events.append({"t": float(result.stopped_at), "kind": "stop", "task": None, "from": None,
                       "to": None, "label": "stopped: %s" % (result.stop_reason or "")})
    events.sort(key=lambda e: e["t"])

    # Checks at evenly spread sample indices (always the first and last).
    picks = sorted(set(np.linspace(0, n_samples - 1, max(2, args.checks)).round().astype(int)))
    checks = []
    for k in picks:
        p = pose(q[k])
        checks.append({"t": float(t[k]), "q": q[k].tolist(), "position": p[:3, 3].tolist(),
                       "rotation": p[:3, :3].tolist()})

    replay = {
        "format": "hitrack-replay-1",
        "scenario": scenario.name, "description": scenario.description,
        "controller": scenario.controller, "law": str(scenario.controller_settings.law).split(".")[-1]
        if hasattr(scenario.controller_settings, "law") else None,
        "plant": scenario.plant,
        "urdf": urdf, "base": base, "tip": tip,
        "joint_names": list(log["joint_names"]),
        "t": t.tolist(), "q": q.tolist(),
        "q_desired": None if q_desired is None else q_desired.tolist(),
        "ee": ee.tolist(), "ee_desired": None if ee_desired is None else ee_desired.tolist(),
        "tasks": tasks, "tau": np.asarray(log["tau"]).tolist(), "events": events,
        "checks": checks,
        "stopped_at": result.stopped_at, "stop_reason": result.stop_reason,
    }

    os.makedirs(args.out_dir, exist_ok=True)
    text = json.dumps(replay)
    with open(os.path.join(args.out_dir, "replay.json"), "w") as f:
        f.write(text)
    if not os.path.exists(args.bundle):
        sys.exit("no bundle at %s: run `node web/build.mjs` first (replay.json written)" % args.bundle)
    with open(args.template) as f:
        template = f.read()
    with open(args.bundle) as f:
        bundle = f.read()
    # The same escaping the C++ writer applies: "</" cannot end the script
    # element early once written as "<\/" (still the same JSON string).
    # One pass over the template, so that neither inserted text is searched
    # for the other placeholder.
    inserts = {"@HITRACK_REPLAY_JSON@": text.replace("</", "<\\/"), "@HITRACK_VIEWER_JS@": bundle}
    html = re.sub("@HITRACK_(REPLAY_JSON|VIEWER_JS)@", lambda m: inserts[m.group(0)], template)
    with open(os.path.join(args.out_dir, "replay.html"), "w") as f:
        f.write(html)
    print("%s: %d samples, %d events, %d checks -> %s" % (
        scenario.name, n_samples, len(events), len(checks), args.out_dir))


if __name__ == "__main__":
    main()
