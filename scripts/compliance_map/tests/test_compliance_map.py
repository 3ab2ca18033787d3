"""Tests of the compliance map's engine (bash scripts/compliance-map.sh --test).

Needs the packaged FMU (target/fmu/fmi2/HillMuscle.fmu) and the venv of
scripts/compliance_map/requirements.txt."""
import os
import signal
import threading
import time

import numpy as np
import pandas as pd
import pytest

from compliance_map import engine, grid, setsim, sim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
FMU = os.path.join(ROOT, "target", "fmu", "fmi2", "HillMuscle.fmu")
pytestmark = pytest.mark.skipif(not os.path.exists(FMU), reason="FMU not packaged")


def small_points(n):
    return grid.points(grid.QUICK)[:n]


@pytest.fixture(scope="module")
def sets(tmp_path_factory):
    """Set FMUs of every muscle count the tests' partitions need (packaged once)."""
    counts = set(setsim.muscle_counts(grid.partitions(small_points(48), 4)))   # kill test
    counts.update(setsim.muscle_counts(grid.partitions(small_points(48), 24)))  # 2 partitions
    counts.add(len(sim.MODES) * 4)                                             # 4 points
    return setsim.package_sets(sorted(counts), str(tmp_path_factory.mktemp("sets")), FMU)


def measures(df):
    """The rows' results: every column but the provenance (engine, timing, worker)."""
    drop = {"engine", "sim_seconds", "partition", "worker_pid"}
    return df[[c for c in df.columns if c not in drop]].sort_values("point_id") \
        .reset_index(drop=True)


def assert_rows_equal(a, b):
    """Every row's every measure equal to the last bit (NaN where NaN)."""
    a, b = measures(a), measures(b)
    assert list(a.columns) == list(b.columns)
    assert len(a) == len(b) and list(a.point_id) == list(b.point_id)
    for col in a.columns:
        x, y = a[col].to_numpy(), b[col].to_numpy()
        if x.dtype.kind == "f":
            same = (x == y) | (np.isnan(x) & np.isnan(y))
        else:
            same = x == y
        assert same.all(), (col, list(a.point_id[~same])[:5], x[~same][:3], y[~same][:3])


def test_modified_r2_matches_the_curl_definition():
    x = np.linspace(0, 1, 50)
    assert sim.modified_r2(np.sin(x), np.sin(x) + 3.0) == pytest.approx(1.0)
    e, r = np.sin(x), np.sin(x) * 0.9
    ee, rr = e - e.mean(), r - r.mean()
    assert sim.modified_r2(e, r) == pytest.approx(1 - np.sum((ee - rr) ** 2) / np.sum(ee**2))


def test_a_point_runs_and_the_rigid_loaded_tendon_starts_equal():
    p = dict(point_id=0, lts_ratio=5.0, eps0=0.049, duration=2.0, activation=1.0,
             direction="shortening")
    row = sim.simulate_point(FMU, p)
    assert row["status"] == "ok", row["error"]
    assert row["lm0"] == pytest.approx(1.1 * sim.model.LMOPT, rel=1e-3)
    assert row["rigidLoaded_r2_lm"] > 0.99
    assert abs(row["rigidLoaded_work_diff_pct"]) < abs(row["rigidLTs_work_diff_pct"])


def test_a_failed_simulation_is_recorded_not_dropped(tmp_path):
    pts = small_points(3)
    pts[1] = dict(pts[1], eps0=-1.0)  # refused by the FMU when set
    out = str(tmp_path)
    engine.run_partition(FMU, out, 0, pts)
    df = engine.collect(out, 1)
    assert list(df.point_id) == [p["point_id"] for p in pts]
    bad = df[df.point_id == pts[1]["point_id"]].iloc[0]
    assert bad.status == "error"
    assert "tendonStrainAtMaxForce" in bad.error or "fmi2SetReal" in bad.error
    assert (df[df.point_id != pts[1]["point_id"]].status == "ok").all()
    # the instance that failed was replaced: the next point runs again
    assert sim.simulate_point(FMU, pts[2])["status"] == "ok"


def test_partition_files_are_atomic_and_a_rerun_skips_them(tmp_path):
    pts = small_points(8)
    parts = grid.partitions(pts, 4)
    out = str(tmp_path)
    r = engine.run_partition(FMU, out, 0, parts[0])
    assert not r["skipped"]
    assert not [f for f in os.listdir(os.path.join(out, "parts")) if ".tmp" in f]
    mtime = os.path.getmtime(engine.part_path(out, 0))
    assert engine.run_partition(FMU, out, 0, parts[0])["skipped"]
    assert os.path.getmtime(engine.part_path(out, 0)) == mtime


@pytest.fixture
def client():
    c, cluster = engine.connect(None, 2)
    yield c
    c.close()
    cluster.close()


def test_killed_worker_partitions_are_retried_nothing_lost_or_duplicated(client, sets, tmp_path):
    pts = small_points(48)
    parts = grid.partitions(pts, 4)          # 12 partitions
    out = str(tmp_path)
    attempts = os.path.join(out, "attempts")
    pids = client.run(os.getpid)             # {worker address: process id}
    killed = {}

    def killer():
        # wait until a worker is inside a partition (its attempt marker exists and its
        # file does not), then SIGKILL that worker process
        deadline = time.time() + 60
        while time.time() < deadline and not killed:
            if os.path.isdir(attempts):
                for m in sorted(os.listdir(attempts)):
                    pid, wpid = int(m.split("-")[0]), int(m.split("-")[1])
                    if wpid in pids.values() and not os.path.exists(engine.part_path(out, pid)) \
                            and os.path.getmtime(os.path.join(attempts, m)) > 0 and pid >= 2:
                        os.kill(wpid, signal.SIGKILL)
                        killed.update(partition=pid, worker=wpid)
                        return
            time.sleep(0.01)

    t = threading.Thread(target=killer)
    t.start()
    # a delay per point keeps each partition running ~0.4 s, so the kill lands mid-task
    stats = engine.run(client, FMU, out, parts, delay=0.1, log=print, key_prefix="killtest",
                       sets=sets)
    t.join()
    assert killed, "no worker was killed"
    df = engine.collect(out, len(parts))
    assert sorted(df.point_id) == [p["point_id"] for p in pts]     # nothing lost
    assert not df.point_id.duplicated().any()                      # nothing duplicated
    assert (df.status == "ok").all() and (df.engine == "set").all()
    # the partition whose worker was killed was run again by another worker process
    redone = df[df.partition == killed["partition"]].worker_pid.unique()
    assert list(redone) != [killed["worker"]]
    starts = [m for m in os.listdir(attempts) if int(m.split("-")[0]) == killed["partition"]]
    assert len(starts) >= 2, starts
    # (a kill that lands just after the file's rename leaves a finished partition: its
    # retry finds the file and skips it, by design)
    assert stats["partitions"] >= len(parts) - 1
    print(f"killed worker {killed['worker']} in partition {killed['partition']}: "
          f"retried by {list(redone)}, {len(df)} rows, 0 lost, 0 duplicated")
    # a rerun finds every partition finished and runs nothing
    again = engine.run(client, FMU, out, parts, log=print, key_prefix="killtest-rerun",
                       sets=sets)
    assert again["partitions"] == 0


def test_force_velocity_law_2_bounds_a_fast_stretch_law_1_does_not():
    # a stretch at 0.375 vmax (peak) at a = 0.1: past the thesis law's pole at k vmax =
    # 0.25 vmax, where law 2 saturates (docs/force-velocity.md)
    p = dict(point_id=0, lts_ratio=1.0, eps0=0.049, duration=0.1, activation=0.1,
             direction="lengthening")
    L, rates, h = sim.movement(p)
    peak = {}
    for law in (1, 2):
        out = sim.instance(FMU, "rigidLoaded").run("rigidLoaded", p["lts_ratio"] * sim.model.LMOPT,
                                                    p["eps0"], p["activation"], L, rates, h, law)
        peak[law] = out[:, 0].max() / sim.model.F0
    assert peak[2] < 0.5, peak
    assert peak[1] > 1.0, peak
    row = sim.simulate_point(FMU, dict(p, force_velocity_law=2))
    assert row["status"] == "ok" and not row["rigid_regularised"]
    assert sim.simulate_point(FMU, p)["rigid_regularised"]


def test_a_set_muscle_is_the_single_fmu_bit_for_bit(sets):
    # one duration, both directions, both laws: 4 points, 12 muscles of one set; every
    # output at every step equal to the single FMU's run of that (point, mode)
    pts = [p for p in grid.points(grid.QUICK) if p["duration"] == 0.3][:2]
    pts += [dict(p, point_id=p["point_id"] + 10**6, force_velocity_law=2) for p in pts]
    specs, lengths, rates = [], [], []
    for k, p in enumerate(pts):
        L, r, h = sim.movement(p)
        lengths.append(L)
        rates.append(r)
        for mode in sim.MODES:
            specs.append((mode, p["lts_ratio"] * sim.model.LMOPT, p["eps0"], p["activation"],
                          int(p.get("force_velocity_law", 1)), k))
    inst = setsim.set_instance(setsim.pick(sets, len(specs)))
    every = inst.run(specs, lengths, rates, h, all_outputs=True)
    read = inst.run(specs, lengths, rates, h)   # the engine's: only the columns it uses
    assert len(every) == len(read) == len(specs)
    for j, (mode, lts, eps0, a, law, k) in enumerate(specs):
        single = sim.instance(FMU, mode).run(mode, lts, eps0, a, lengths[k], rates[k], h, law)
        assert every[j].shape == single.shape == (sim.STEPS + 1, len(sim.OUTPUTS))
        same = every[j] == single
        assert same.all(), (pts[k]["point_id"], mode, np.argwhere(~same)[:3])
        cols = list(setsim.READ[mode])
        assert (read[j][:, cols] == single[:, cols]).all(), (pts[k]["point_id"], mode)
        others = [i for i in range(len(sim.OUTPUTS)) if i not in cols]
        assert np.isnan(read[j][:, others]).all()


def test_set_engine_rows_equal_single_engine_rows(sets, tmp_path):
    # the quick grid's first two partitions (48 points, 4 durations each), both engines
    parts = grid.partitions(grid.points(grid.QUICK), 24)[:2]
    for pid, pts in enumerate(parts):
        engine.run_partition(FMU, str(tmp_path / "single"), pid, pts)
        engine.run_partition(FMU, str(tmp_path / "set"), pid, pts, sets=sets)
    a = engine.collect(str(tmp_path / "single"), 2)
    b = engine.collect(str(tmp_path / "set"), 2)
    assert (a.engine == "single").all() and (b.engine == "set").all()
    assert (b.status == "ok").all() and len(b) == 48
    assert_rows_equal(a, b)


def test_a_set_that_fails_reruns_its_points_on_the_single_engine(sets, tmp_path):
    pts = small_points(6)                    # one duration: one set run of 18 muscles
    pts[1] = dict(pts[1], eps0=-1.0)         # refused by the set: the whole group fails
    engine.run_partition(FMU, str(tmp_path / "set"), 0, pts, sets=sets)
    engine.run_partition(FMU, str(tmp_path / "single"), 0, pts)
    b = engine.collect(str(tmp_path / "set"), 1)
    bad = b[b.point_id == pts[1]["point_id"]].iloc[0]
    assert bad.status == "error" and "tendonStrainAtMaxForce" in bad.error
    # the set's message names the muscle by its point and mode
    assert f"(point {pts[1]['point_id']} " in bad.engine, bad.engine
    assert b.engine.str.startswith("single (set failed").all()
    assert (b[b.point_id != pts[1]["point_id"]].status == "ok").all()
    assert_rows_equal(engine.collect(str(tmp_path / "single"), 1), b)
    # the set instance was replaced: the next group runs on the set again
    rows = setsim.simulate_points(sets, FMU, small_points(6))
    assert [r["engine"] for r in rows] == ["set"] * 6
    assert all(r["status"] == "ok" for r in rows)
