"""The distributed engine: one dask task per partition of grid points.

- Each task runs its points on the worker's cached FMU instances and writes its rows to `parts/part-NNNNN.parquet` atomically (a temporary file in the same
  folder, then os.replace), so a partition file is either complete or absent.
- A rerun (or a retried task) skips partitions whose file exists.
- A simulation that fails is a row with status "error" and its message, never dropped.
- A worker that dies (killed, crashed) loses only its running task: the scheduler
  reschedules it on another worker (dask's `allowed-failures`, and `retries` for Python
  exceptions); `attempts/` records who started what, for the fault test.
- Two engines run a partition's points, with the same results: `single` (sim.py: three
  simulations of the HillMuscle FMU per point, one after the other) and `set` (setsim.py:
  the partition's simulations of one duration as the muscles of one muscle-set FMU).
"""
import logging
import os
import time
import uuid

import pandas as pd

from . import setsim, sim

ENGINES = ("set", "single")


def part_path(out_dir, pid):
    return os.path.join(out_dir, "parts", f"part-{pid:05d}.parquet")


def run_partition(fmu_path, out_dir, pid, pts, delay=0.0, sets=None):
    """Run one partition, on the set engine with `sets` ({muscles: set FMU path}, from
    `prepare`), else on the single engine; returns a small summary (no data: the data is
    the file)."""
    path = part_path(out_dir, pid)
    if os.path.exists(path):
        return dict(pid=pid, skipped=True, n=len(pts), seconds=0.0, cpu=0.0, sims=0,
                    worker=os.getpid())
    os.makedirs(os.path.join(out_dir, "attempts"), exist_ok=True)
    os.makedirs(os.path.join(out_dir, "parts"), exist_ok=True)
    marker = os.path.join(out_dir, "attempts", f"{pid:05d}-{os.getpid()}-{uuid.uuid4().hex[:6]}")
    open(marker, "w").close()
    t0, c0 = time.perf_counter(), time.thread_time()
    if sets:
        rows = setsim.simulate_points(sets, fmu_path, pts)
        if delay:
            time.sleep(delay * len(pts))
    else:
        rows = []
        for p in pts:
            rows.append(sim.simulate_point(fmu_path, p))
            if delay:
                time.sleep(delay)
    seconds = time.perf_counter() - t0
    cpu = time.thread_time() - c0  # this task's own CPU time (the machine may be shared)
    df = pd.DataFrame(rows)
    df["partition"] = pid
    df["worker_pid"] = os.getpid()
    tmp = f"{path}.tmp-{os.getpid()}-{uuid.uuid4().hex[:8]}"
    df.to_parquet(tmp, index=False)
    os.replace(tmp, path)
    return dict(pid=pid, skipped=False, n=len(pts), seconds=seconds, cpu=cpu,
                sims=len(pts) * len(sim.MODES), worker=os.getpid())


def prepare(engine, fmu_path, out_dir, parts, log=print):
    """What run() needs for `engine`: None for the single engine; for the set engine, the
    set FMUs of the muscle counts the partitions need, packaged into out_dir/sets."""
    if engine not in ENGINES:
        raise ValueError(f"engine {engine!r} is none of {ENGINES}")
    if engine == "single":
        return None
    todo = [pts for pid, pts in enumerate(parts) if not os.path.exists(part_path(out_dir, pid))]
    counts = setsim.muscle_counts(todo)
    if not counts:
        return None
    t0 = time.perf_counter()
    sets = setsim.package_sets(counts, os.path.join(out_dir, "sets"), fmu_path)
    log(f"packaged {len(sets)} set FMUs ({', '.join(map(str, counts))} muscles) in "
        f"{time.perf_counter() - t0:.2f} s")
    return sets


def connect(scheduler=None, workers=None):
    """A client of an existing scheduler, or of a new LocalCluster with one
    single-threaded worker process per core."""
    from dask.distributed import Client, LocalCluster
    if scheduler:
        return Client(scheduler), None
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=":0", silence_logs=logging.ERROR)
    return Client(cluster), cluster


def run(client, fmu_path, out_dir, parts, delay=0.0, log=print, key_prefix="cm", sets=None):
    """Submit every unfinished partition and wait; returns the run's statistics. `sets`
    (from `prepare`) selects the set engine."""
    os.makedirs(os.path.join(out_dir, "parts"), exist_ok=True)
    todo = [(pid, pts) for pid, pts in enumerate(parts)
            if not os.path.exists(part_path(out_dir, pid))]
    done_before = len(parts) - len(todo)
    total_pts = sum(len(p) for p in parts)
    log(f"{len(parts)} partitions ({total_pts} grid points), {done_before} already done, "
        f"{len(todo)} to run on {len(client.scheduler_info()['workers'])} workers")
    from dask.distributed import as_completed
    fmu_path = os.path.abspath(fmu_path)
    out_dir = os.path.abspath(out_dir)
    t0 = time.perf_counter()
    futures = [client.submit(run_partition, fmu_path, out_dir, pid, pts, delay, sets,
                             key=f"{key_prefix}-{pid:05d}", retries=3, pure=False)
               for pid, pts in todo]
    results, last = [], 0.0
    n_done_pts = 0
    for fut in as_completed(futures):
        r = fut.result()
        results.append(r)
        n_done_pts += r["n"]
        now = time.perf_counter()
        if now - last > 2.0 or len(results) == len(futures):
            last = now
            el = now - t0
            sims = sum(x["sims"] for x in results)
            eta = el / len(results) * (len(futures) - len(results))
            log(f"  {len(results) + done_before}/{len(parts)} partitions, "
                f"{n_done_pts} points, {sims / el:.0f} simulations/s, "
                f"{el:.1f} s elapsed, eta {eta:.0f} s")
    wall = time.perf_counter() - t0
    ran = [r for r in results if not r["skipped"]]
    return dict(wall=wall, partitions=len(ran), points=sum(r["n"] for r in ran),
                sims=sum(r["sims"] for r in ran),
                task_seconds=sum(r["seconds"] for r in ran),
                task_cpu=sum(r["cpu"] for r in ran),
                workers=len(client.scheduler_info()["workers"]))


def collect(out_dir, n_parts=None):
    """All partition files as one frame (checks none is missing when n_parts given)."""
    d = os.path.join(out_dir, "parts")
    files = sorted(f for f in os.listdir(d) if f.endswith(".parquet"))
    if n_parts is not None and len(files) != n_parts:
        raise RuntimeError(f"{len(files)} partition files, expected {n_parts}")
    return pd.concat([pd.read_parquet(os.path.join(d, f)) for f in files], ignore_index=True)


def load_sets(sets):
    """Load the set FMUs in this worker process (for a warm-up outside the timing)."""
    for path in sets.values():
        setsim.set_instance(path)
    return len(sets)


def noop(x):
    return x


def scheduler_overhead(client, n=2000):
    """Seconds per task of the scheduler round trip alone (tasks that do nothing)."""
    client.gather(client.map(noop, range(50), pure=False))  # warm up
    t0 = time.perf_counter()
    client.gather(client.map(noop, range(n), pure=False))
    return (time.perf_counter() - t0) / n
