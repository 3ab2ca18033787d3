"""python -m compliance_map [run|bench] ... (scripts/compliance-map.sh is the front end)."""
import argparse
import json
import os
import sys
import time

from . import analyze, engine, grid, sim


def log(msg):
    print(f"[compliance-map] {msg}", flush=True)


def cmd_run(args):
    spec = grid.QUICK if args.quick else grid.FULL
    args.partition_size = args.partition_size or (24 if args.quick else 60)
    pts = grid.points(spec)
    if args.limit:
        pts = pts[:args.limit]
    law = args.force_velocity_law
    extra = f"{sim.STEPS}-{sim.AMPLITUDE}-{args.partition_size}-{args.limit}"
    if law != 1:  # law 1's grids keep their hash (and their results)
        extra += f"-law{law}"
        for p in pts:
            p["force_velocity_law"] = law
    h = grid.spec_hash(spec, extra)
    name = ("quick" if args.quick else "full") + ("" if law == 1 else f"-law{law}")
    out = args.out or os.path.join("target", "compliance-map", name)
    os.makedirs(out, exist_ok=True)
    manifest = os.path.join(out, "grid.json")
    if os.path.exists(manifest):
        old = json.load(open(manifest))
        if old.get("hash") != h:
            sys.exit(f"{out} holds the results of another grid ({old.get('hash')} != {h}); "
                     "use another --out or remove it")
    else:
        with open(manifest, "w") as f:
            json.dump(dict(hash=h, spec=spec, steps=sim.STEPS, amplitude=sim.AMPLITUDE, law=law,
                           partition_size=args.partition_size, points=len(pts)), f, indent=1)
    parts = grid.partitions(pts, args.partition_size)
    sets = engine.prepare(args.engine, args.fmu, out, parts, log=log)
    client, cluster = engine.connect(args.scheduler, args.workers)
    try:
        log(f"engine: {args.engine}")
        stats = engine.run(client, args.fmu, out, parts, log=log, key_prefix=f"cm-{h}",
                           sets=sets)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    df = engine.collect(out, len(parts))
    dup = df.point_id.duplicated().sum()
    if dup or len(df) != len(pts):
        sys.exit(f"{len(df)} rows for {len(pts)} points, {dup} duplicated")
    df.sort_values("point_id").to_parquet(os.path.join(out, "results.parquet"), index=False)
    df.sort_values("point_id").to_csv(os.path.join(out, "results.csv.gz"), index=False)
    bench = None
    bpath = os.path.join(out, "..", "bench.md")
    if os.path.exists(bpath):
        bench = open(bpath).read()
    analyze.report(df, out, bench=bench)
    n_err = int((df.status != "ok").sum())
    log(f"{len(df)} points ({2 * len(df)} pairs, {len(sim.MODES) * len(df)} simulations), "
        f"{n_err} with errors; this run: {stats['sims']} simulations in {stats['wall']:.1f} s "
        f"on {stats['workers']} workers; {out}/report.md")


def cmd_bench(args):
    """Throughput of each engine with 1, 2, ... workers on the first N points of the full
    grid, in one run (before: the single engine, after: the set engine)."""
    args.partition_size = args.partition_size or 60
    pts = grid.points(grid.FULL)[:args.points]
    parts = grid.partitions(pts, args.partition_size)
    rows = []
    for eng in args.engines:
        for n in args.workers_list:
            out = os.path.join(args.out, "bench", f"{eng}-{n}w-{int(time.time())}")
            warm_pts = pts[:n * 4]
            warm = os.path.join(out, "warm")
            warm_parts = grid.partitions(warm_pts, 4)
            warm_sets = engine.prepare(eng, args.fmu, warm, warm_parts, log=lambda m: None)
            t0 = time.perf_counter()
            sets = engine.prepare(eng, args.fmu, out, parts, log=log)
            pack = time.perf_counter() - t0
            client, cluster = engine.connect(None, n)
            try:
                # warm-up: every worker loads the FMUs (not timed): a few points, then the
                # benchmark's own sets (a no-op task per worker loads them)
                engine.run(client, args.fmu, warm, warm_parts, log=lambda m: None,
                           key_prefix=f"warm-{eng}-{n}", sets=warm_sets)
                if sets:
                    client.run(engine.load_sets, sets)
                s = engine.run(client, args.fmu, out, parts, log=log,
                               key_prefix=f"bench-{eng}-{n}", sets=sets)
                ovh = engine.scheduler_overhead(client)
            finally:
                client.close()
                cluster.close()
            rows.append(dict(engine=eng, workers=n, sims=s["sims"], wall=s["wall"],
                             rate=s["sims"] / s["wall"],
                             per_sim_ms=1000 * s["task_seconds"] / s["sims"],
                             cpu_ms=1000 * s["task_cpu"] / s["sims"],
                             per_task_ms=1000 * s["task_seconds"] / s["partitions"],
                             overhead_ms=1000 * ovh, pack=pack,
                             efficiency=s["task_seconds"] / (s["wall"] * n)))
            log(f"{eng} engine, {n} workers: {rows[-1]['rate']:.0f} simulations/s")
    sims_per_task = args.partition_size * len(sim.MODES)
    lines = [f"Measured on this machine ({os.cpu_count()} cores, load average "
             f"{os.getloadavg()[0]:.1f} at the end), first {len(pts)} grid points of the full "
             f"grid, partitions of {args.partition_size} points ({sims_per_task} simulations "
             "per task), FMUs loaded once per worker (warm-up not timed; the set engine's "
             "packaging before the run is the `packaging` column, not in the wall time; "
             "per simulation: the tasks' wall time, CPU: the task threads' CPU time, "
             "which another load on the machine inflates less).", "",
             "| engine | workers | simulations | wall [s] | simulations/s | per worker | "
             "per simulation [ms] | CPU per simulation [ms] | per task [ms] | packaging [s] | "
             "scheduler round trip per no-op task [ms] | busy fraction |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['engine']} | {r['workers']} | {r['sims']} | {r['wall']:.2f} | "
                     f"{r['rate']:.0f} | {r['rate'] / r['workers']:.0f} | "
                     f"{r['per_sim_ms']:.3f} | {r['cpu_ms']:.3f} | {r['per_task_ms']:.1f} | "
                     f"{r['pack']:.2f} | "
                     f"{r['overhead_ms']:.2f} | {r['efficiency']:.2f} |")
    by = {(r["engine"], r["workers"]): r for r in rows}
    for n in args.workers_list:
        if ("single", n) in by and ("set", n) in by:
            lines.append("")
            a, b = by[("single", n)], by[("set", n)]
            lines.append(f"{n} workers: set / single = {b['rate'] / a['rate']:.1f}x "
                         f"simulations/s, {a['cpu_ms'] / b['cpu_ms']:.1f}x in CPU time per "
                         "simulation")
    best = max(rows, key=lambda r: r["rate"] / r["workers"])
    per_sim = min(r["per_sim_ms"] for r in rows if r["engine"] == best["engine"]) / 1000
    task = best["per_task_ms"] / 1000
    ovh = min(r["overhead_ms"] for r in rows) / 1000
    ideal = 100 / per_sim
    sched_cap = sims_per_task / ovh
    lines += ["", f"On paper, 100 workers ({best['engine']} engine): 100 / "
              f"{per_sim * 1000:.3f} ms = {ideal:.0f} simulations/s "
              f"if the workers were the limit; the scheduler hands out at most about 1 / "
              f"{ovh * 1000:.2f} ms = {1 / ovh:.0f} tasks/s, i.e. {sched_cap:.0f} simulations/s at "
              f"{sims_per_task} simulations per task, so 100 workers would give about "
              f"{min(ideal, sched_cap):.0f} simulations/s "
              f"({'worker-bound' if ideal < sched_cap else 'scheduler-bound: use larger partitions'}); "
              f"a task of {task * 1000:.0f} ms keeps the scheduler's share at "
              f"{100 * ovh / task:.1f} % per worker, and the 32,400 simulations of the full grid "
              f"take about {32400 / min(ideal, sched_cap):.1f} s plus start-up."]
    text = "\n".join(lines) + "\n"
    with open(os.path.join(args.out, "bench.md"), "w") as f:
        f.write(text)
    print(text)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="compliance_map")
    sub = ap.add_subparsers(dest="cmd")
    r = sub.add_parser("run")
    b = sub.add_parser("bench")
    for p in (r, b):
        p.add_argument("--fmu", default="target/fmu/fmi2/HillMuscle.fmu")
        p.add_argument("--partition-size", type=int, default=0,
                       help="grid points per task (default 60; 24 with --quick)")
    r.add_argument("--quick", action="store_true")
    r.add_argument("--engine", choices=engine.ENGINES, default="set",
                   help="set (default): a partition's simulations of one duration as the "
                        "muscles of one muscle-set FMU; single: one HillMuscle simulation "
                        "each (the same results)")
    r.add_argument("--force-velocity-law", type=int, choices=[1, 2], default=1,
                   help="1: the thesis' law (default, the map of docs/compliance-map.md); "
                        "2: the eccentric-saturating law (results in full-law2/, quick-law2/)")
    r.add_argument("--scheduler")
    r.add_argument("--workers", type=int)
    r.add_argument("--out")
    r.add_argument("--limit", type=int, default=0, help="only the first N grid points")
    b.add_argument("--points", type=int, default=1800)
    b.add_argument("--engines", type=lambda s: s.split(","), default=["single", "set"],
                   help="engines to measure, comma-separated (default single,set)")
    b.add_argument("--workers-list", type=lambda s: [int(x) for x in s.split(",")],
                   default=[1, 2])
    b.add_argument("--out", default=os.path.join("target", "compliance-map"))
    args = ap.parse_args(argv)
    if args.cmd == "bench":
        cmd_bench(args)
    else:
        if args.cmd is None:
            args = r.parse_args(argv or [])
        cmd_run(args)


if __name__ == "__main__":
    main()
