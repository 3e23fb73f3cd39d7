"""hitrack.sweep: scenario variants run locally and on a Dask cluster.

The sweep is Fig. 4 (d) (scenarios/fig4d.yaml: the planar 2R arm driven into
its stretched, singular configuration, the Cartesian task backed up by the
joint task) from 200 random initial states around q_d(0).

Run with the module on the path: PYTHONPATH=build/python python3 -m pytest tests/python
"""

import math
import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

import hitrack
from hitrack.sweep import apply_overrides

ROOT = Path(__file__).resolve().parents[2]
FIG4D = ROOT / "scenarios" / "fig4d.yaml"

# Initial offsets q0 - q_d(0): up to 0.05 rad per joint, the size of the
# file's own (0.05, -0.05).
OFFSET_BOUND = 0.05
VARIANTS = 200
SEED = 20240417


def fig4d_document():
    with open(FIG4D, encoding="utf-8") as f:
        return yaml.safe_load(f)


LINK_LENGTHS = [link["length"] for link in fig4d_document()["robot"]["planar"]["links"]]


def tip_position(q):
    """End-effector position of the planar 2R arm (its closed-form map)."""
    l1, l2 = LINK_LENGTHS
    return np.array([l1 * math.cos(q[0]) + l2 * math.cos(q[0] + q[1]),
                     l1 * math.sin(q[0]) + l2 * math.sin(q[0] + q[1])])


@pytest.fixture(scope="module")
def offsets():
    rng = np.random.default_rng(SEED)
    return rng.uniform(-OFFSET_BOUND, OFFSET_BOUND, size=(VARIANTS, 2))


@pytest.fixture(scope="module")
def variations(offsets):
    # numpy rows on purpose: sweep() converts them for YAML and for the rows
    return [{"initial.q.offset": row} for row in offsets]


@pytest.fixture(scope="module")
def local_rows(variations):
    return hitrack.sweep(FIG4D, variations, max_workers=2)


@pytest.fixture(scope="module")
def dask_client():
    import distributed  # a test dependency (scripts/setup.sh --test): missing is an error

    # the workers are new processes: they find hitrack through PYTHONPATH.
    # The package directory is taken as imported (not resolved: in the build
    # tree its .py files are links into python/hitrack/, which has no _hitrack).
    package_parent = os.path.dirname(os.path.dirname(os.path.abspath(hitrack.__file__)))
    saved = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (package_parent, saved) if p)
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
    client = distributed.Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()
        if saved is None:
            del os.environ["PYTHONPATH"]
        else:
            os.environ["PYTHONPATH"] = saved


# tornado (under distributed 2022.12) deprecates what distributed still calls
@pytest.mark.filterwarnings("ignore:make_current is deprecated:DeprecationWarning")
def test_local_and_dask_rows_are_identical(local_rows, dask_client, variations):
    fractions = []
    dask_rows = hitrack.sweep(FIG4D, variations, client=dask_client, progress=fractions.append)
    assert len(fractions) == VARIANTS and fractions[-1] == 1.0
    assert len(local_rows) == VARIANTS
    pd.testing.assert_frame_equal(local_rows, dask_rows, check_exact=True)
    # exact means bit for bit: compare the float columns' bytes as well
    for column in local_rows.columns:
        if local_rows[column].dtype == np.float64:
            assert np.array_equal(local_rows[column].to_numpy().view(np.uint64),
                                  dask_rows[column].to_numpy().view(np.uint64)), column


def test_rows_hold_the_overrides_in_variant_order(local_rows, offsets):
    assert list(local_rows["variant"]) == list(range(VARIANTS))
    np.testing.assert_array_equal(local_rows["initial.q.offset[0]"], offsets[:, 0])
    np.testing.assert_array_equal(local_rows["initial.q.offset[1]"], offsets[:, 1])
    records = local_rows.to_dict("records")
    assert records[7]["initial.q.offset[1]"] == offsets[7, 1]
    assert "wall_seconds" not in local_rows.columns


def test_every_initial_state_tracks_the_whole_trajectory(local_rows, offsets):
    """Fig. 4 (d) from every initial state: the run completes, passes the
    stretched configuration and ends on the path."""
    assert local_rows["completed"].all()
    assert local_rows["stop_reason"].isna().all()
    assert (local_rows["steps"] == 5501).all()  # 5.5 s at 1 ms, both ends included

    # The reference reaches the stretched pose (rank of J-bar_1 drops to 1)
    # and leaves it (back to 2) in every run, whatever the start.
    assert (local_rows["ee_position.min_rank"] == 1).all()
    assert (local_rows["ee_position.final_rank"] == 2).all()
    assert (local_rows["ee_position.rank_changes"] >= 2).all()

    # Bound on the final error from the gains alone (footnote 7: K' = 100 E,
    # D' = 5 Lambda). The last second (4.5-5.5 s) of q_d is a dwell, and the
    # slowest closed-loop mode of (21) is s, which decays at 5 1/s (D' = 5
    # Lambda in Lambda s' = -(Gamma_d + D) s; x~ follows s at K' = 100 1/s).
    # Even if the whole initial error were still there at 4.5 s, that second
    # would shrink it by exp(-5). The initial error is at most
    # (l1 + l2)(|dq1| + |dq2|) <= 2 (l1 + l2) 0.05 m = 0.1 m (each joint turns
    # the tip about a point at most l1 + l2 away), so the bound is 6.7e-4 m.
    initial_bound = sum(LINK_LENGTHS) * 2.0 * OFFSET_BOUND
    bound = initial_bound * math.exp(-5.0 * 1.0)
    assert bound < 1e-3
    assert (local_rows["ee_position.final_error"] < bound).all()

    # The largest Cartesian error of a run is at least its initial one,
    # |f(q_d(0) + offset) - f(q_d(0))| (the maximum includes t = 0); and the
    # initial error is in fact the largest, to 1e-6 relative: passing the
    # singular configuration adds no error of its own in (d). (The error
    # starts at rest, q'(0) = q'_d(0) = 0, and the first steps of the
    # reference's motion may add a few 1e-10 m before the decay takes over.)
    qd0 = np.array(fig4d_document()["trajectories"]["qd"]["waypoints"][0])
    initial = np.array([np.linalg.norm(tip_position(qd0 + o) - tip_position(qd0)) for o in offsets])
    max_error = local_rows["ee_position.max_error"].to_numpy()
    assert (max_error >= initial * (1.0 - 1e-12)).all()
    assert (max_error <= initial * (1.0 + 1e-6)).all()
    # so different starts give different rows
    assert local_rows["ee_position.max_error"].nunique() == VARIANTS


def test_overrides_reach_the_run():
    # a loaded Scenario stands for its file
    rows = hitrack.sweep(hitrack.load_scenario(str(FIG4D)), [
        {},                                        # the file as it is
        {"controller.svd_threshold": 0.02},        # epsilon of the truncated SVD
        {"stack[0].gains.stiffness": 50},          # K'_1
        {"simulation.max_abs_tau": 1e6},           # a key the file lacks: added
    ], max_workers=2)
    assert rows["completed"].all()
    baseline = rows.iloc[0]
    # a different epsilon truncates at another singular value (the closest one
    # seen is on the other side of 0.05)
    assert rows.loc[1, "ee_position.closest_singular_value_to_threshold"] != \
        baseline["ee_position.closest_singular_value_to_threshold"]
    # half the stiffness, half the torque at t = 0 (there tau = J-bar^T Lambda K' x~ with v = 0)
    assert rows.loc[2, "max_abs_tau"] == pytest.approx(baseline["max_abs_tau"] / 2, rel=1e-6)
    # the added key is the default (1e6): the same run, bit for bit
    overrides = ["variant", "controller.svd_threshold", "stack[0].gains.stiffness",
                 "simulation.max_abs_tau"]
    results = [c for c in rows.columns if c not in overrides]
    assert rows.loc[3, results].equals(baseline[results])
    assert rows.loc[3, "simulation.max_abs_tau"] == 1e6


def test_key_paths_that_are_not_in_the_document_raise_key_error():
    document = fig4d_document()
    cases = {
        "initial.x.offset": "no key 'x'",             # a missing intermediate map
        "stack[2].gains.stiffness": "2 entries",      # an index out of range
        "initial[0]": "not a list",                   # an index into a map
        "initial.q.offset.first": "not a map",        # a key into a list
        "initial.q.offset[2]": "2 entries",           # the last step out of range: not added
    }
    for key_path, reason in cases.items():
        with pytest.raises(KeyError, match=r"variant 1: key path '%s'.*%s"
                           % (key_path.replace("[", r"\[").replace("]", r"\]"), reason)):
            hitrack.sweep(FIG4D, [{}, {key_path: 1.0}])
    with pytest.raises(ValueError, match="malformed key path"):
        apply_overrides(document, {"stack[x].gains": 1}, 0)
    # a Scenario that has no file cannot be varied
    with pytest.raises(ValueError, match="not loaded from a file"):
        hitrack.sweep(hitrack.parse_scenario(FIG4D.read_text(), "<string>", str(FIG4D.parent)),
                      [{}])
    # a new last key in an existing map is added, the document left alone
    variant = apply_overrides(document, {"simulation.max_abs_qd": 500.0}, 0)
    assert variant["simulation"]["max_abs_qd"] == 500.0
    assert "max_abs_qd" not in document["simulation"]


def test_an_invalid_variant_raises_with_its_index():
    # three numbers for a 2-joint arm: ScenarioError at initial.q.offset
    variations = [{}, {}, {"initial.q.offset": [0.01, 0.02, 0.03]}, {}]
    expected = (r"^variant 2 \(initial\.q\.offset=\[0\.01, 0\.02, 0\.03\]\): "
                r"fig4d\[variant 2\]: initial\.q\.offset: expected a list of 2 numbers")
    with pytest.raises(hitrack.ScenarioError, match=expected) as info:
        hitrack.sweep(FIG4D, variations, max_workers=2)
    assert isinstance(info.value, ValueError)
    assert info.value.file == "fig4d[variant 2]"
    assert info.value.key_path == "initial.q.offset"
    assert "expected a list of 2 numbers" in info.value.message


def test_an_invalid_variant_is_recorded_on_request():
    variations = [{}, {"initial.q.offset": [0.01, 0.02, 0.03]}, {"stack[0].gains.stiffness": -1}]
    fractions = []
    rows = hitrack.sweep(FIG4D, variations, max_workers=2, errors="record",
                         progress=fractions.append)
    assert fractions == sorted(fractions) and fractions[-1] == 1.0 and len(fractions) == 3
    assert rows["error"].isna().tolist() == [True, False, False]
    assert rows.loc[1, "error_type"] == "ScenarioError"
    assert "initial.q.offset" in rows.loc[1, "error"]
    assert "stack[0].gains.stiffness" in rows.loc[2, "error"]
    assert rows.loc[0, "completed"] == True  # noqa: E712  (object column: True/NaN)
    assert rows.loc[1:, "ee_position.final_error"].isna().all()
    assert rows.loc[1, "initial.q.offset[2]"] == 0.03


@pytest.mark.filterwarnings("ignore:make_current is deprecated:DeprecationWarning")
def test_an_invalid_variant_raises_with_its_index_on_dask(dask_client):
    variations = [{}, {"stack[0].gains.stiffness": -1}, {"initial.q.offset": [0.0]}]
    expected = r"^variant 1 \(stack\[0\]\.gains\.stiffness=-1\)"
    with pytest.raises(hitrack.ScenarioError, match=expected):
        hitrack.sweep(FIG4D, variations, client=dask_client)
