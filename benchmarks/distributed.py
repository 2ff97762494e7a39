"""The same sweep in-process and on local dask clusters, in one run.

    python benchmarks/distributed.py [--quick] [--workers 2] [--repeat 2]

Three problems, all the seed 000 spur pair with event location on:

* ``work``: a grid sweep with a few chunks of real work each; timed
  in-process (Taichi on all cores of this process) and on a LocalCluster of
  1 and of N worker processes (1 dask thread each, Taichi on cores/N
  threads each, for both cluster sizes). Parallel efficiency = T(1 worker) /
  (N * T(N workers)); the speed-up against the in-process driver is reported
  as well (on N cores that driver already uses every core), and the worker
  utilisation (sum of task compute time / (N * wall)), which does not depend
  on how busy the machine's cores were with other work; the CPU share (CPU
  time / wall time of the task computations) tells how much of its cores a
  worker got;
* ``tiny``: many chunks of one parameter point and a short run each, so that
  the wall time is mostly per-task overhead: scheduling, pickling, opening
  the archive, writing the region, the client's completion record. Chunk
  overhead per task = (N * wall - sum of the tasks' compute time) / tasks
  on the cluster, and (wall - compute) / chunks in-process (there: writing
  and recording only);
* the archives of every run are checked identical (content hash).

Cluster start-up and Taichi compilation are excluded (every cluster is warmed
up on the same problem first; the warm-up and start-up times are reported).
Writes ``benchmarks/results/distributed.json``.
"""
import argparse
import json
import os
import platform
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# this file is called distributed.py: keep its folder off the path so that
# `import distributed` finds the package
sys.path = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]
sys.path.insert(0, str(ROOT))

from gearti.spec import parse_spec  # noqa: E402

SPEC = """
[sweep]
model = "spur000"
name = "{name}"
[params]
D = 0.2
Fm = 0.1
E = 0.2
xi = 0.05
kappa = 0.18
[axes.w]
linspace = [0.3, 2.1, {nw}]
[initial]
mode = "grid"
X = [-1.0, 1.0, {nx}]
V = [-1.0, 1.0, {nx}]
[integration]
steps_per_period = {spp}
transient = {transient}
record = 32
[analysis]
max_period = 16
[output]
chunk = {chunk}
"""


def problem(kind, quick):
    if kind == "work":
        kw = dict(nw=16 if quick else 32, nx=8 if quick else 16, spp=128, transient=50 if quick else 100, chunk=4)
    else:
        kw = dict(nw=24 if quick else 48, nx=2, spp=32, transient=16, chunk=1)
    return parse_spec(SPEC.format(name=kind, **kw))


def inprocess(spec, path):
    """In-process driver, timing compute (run_chunk) separately from the rest."""
    import gearti.sweep as sw

    compute = [0.0]
    orig = sw.run_chunk

    def timed(*a, **k):
        t = time.perf_counter()
        try:
            return orig(*a, **k)
        finally:
            compute[0] += time.perf_counter() - t

    shutil.rmtree(path, ignore_errors=True)
    sw.run_chunk = timed
    try:
        t = time.perf_counter()
        ds = sw.run_sweep(spec, str(path), progress=False)
        wall = time.perf_counter() - t
    finally:
        sw.run_chunk = orig
    return ds, wall, compute[0]


def on_cluster(client, spec, path):
    from gearti.distributed import run_sweep_dask

    shutil.rmtree(path, ignore_errors=True)
    stats = {}
    t = time.perf_counter()
    ds = run_sweep_dask(spec, str(path), progress=False, client=client, stats=stats)
    wall = time.perf_counter() - t
    return ds, wall, sum(x["compute_s"] for x in stats["tasks"]), stats


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "distributed.json"))
    a = ap.parse_args()
    from distributed import Client, LocalCluster

    ncpu = os.cpu_count()
    tmp = Path(tempfile.mkdtemp(prefix="gearti-bench-"))
    specs = {k: problem(k, a.quick) for k in ("work", "tiny")}
    res = {"machine": dict(cpus=ncpu, platform=platform.platform(), python=platform.python_version(),
                           loadavg_start=os.getloadavg()),
           "quick": a.quick, "problems": {}}
    hashes = {k: set() for k in specs}
    for k, s in specs.items():
        res["problems"][k] = dict(members=len(s.axes["w"]) * s.n_ic, chunks=-(-len(s.axes["w"]) // s.output["chunk"]),
                                  members_per_chunk=s.output["chunk"] * s.n_ic, steps_per_period=s.scheme.steps_per_period,
                                  periods=s.scheme.transient + s.scheme.record)

    # in-process (warm-up compiles the kernels)
    t = time.perf_counter()
    inprocess(specs["tiny"], tmp / "warm.zarr")
    warm_in = time.perf_counter() - t
    rows = {"inprocess": {"warmup_s": warm_in}}
    for k, s in specs.items():
        best = None
        for _ in range(a.repeat):
            ds, wall, comp = inprocess(s, tmp / f"in-{k}.zarr")
            hashes[k].add(ds.attrs["content_hash"])
            if best is None or wall < best[0]:
                best = (wall, comp)
        rows["inprocess"][k] = dict(wall_s=best[0], compute_s=best[1])
        print(f"in-process          {k:5s} wall {best[0]:7.2f} s  compute {best[1]:7.2f} s", flush=True)

    for n in sorted({1, a.workers}):
        t = time.perf_counter()
        # the same Taichi threads per worker for every cluster size (cores / N)
        threads = max(1, ncpu // a.workers)
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                               env={"GEARTI_THREADS": str(threads)})
        client = Client(cluster)
        start = time.perf_counter() - t
        t = time.perf_counter()
        on_cluster(client, specs["tiny"], tmp / "warm.zarr")
        warm = time.perf_counter() - t
        row = {"startup_s": start, "warmup_s": warm, "taichi_threads_per_worker": threads}
        for k, s in specs.items():
            best = None
            for _ in range(a.repeat):
                ds, wall, comp, st = on_cluster(client, s, tmp / f"c{n}-{k}.zarr")
                hashes[k].add(ds.attrs["content_hash"])
                if best is None or wall < best[0]:
                    best = (wall, comp, st)
            wall, comp, st = best
            ntask = len(st["tasks"])
            cpu = sum(x["compute_cpu_s"] for x in st["tasks"])
            row[k] = dict(wall_s=wall, compute_s=comp, tasks=ntask, compute_cpu_s=cpu,
                          # CPU time / wall time of the task computations: < Taichi threads
                          # per worker means the cores were shared with other processes
                          cpu_share=cpu / comp, loadavg=os.getloadavg()[0],
                          write_s_per_task=sum(x["write_s"] for x in st["tasks"]) / ntask,
                          overhead_s_per_task=(n * wall - comp) / ntask,
                          members_per_s=res["problems"][k]["members"] / wall)
            print(f"cluster {n} worker(s) {k:5s} wall {wall:7.2f} s  compute {comp:7.2f} s  "
                  f"overhead/task {row[k]['overhead_s_per_task'] * 1e3:6.1f} ms  cpu share {cpu / comp:4.2f}",
                  flush=True)
        rows[f"cluster{n}"] = row
        client.close()
        cluster.close()

    N = a.workers
    w = {k: rows[k]["work"]["wall_s"] for k in rows if "work" in rows[k]}
    tiny_in = rows["inprocess"]["tiny"]
    summary = dict(
        workers=N,
        parallel_efficiency=w["cluster1"] / (N * w[f"cluster{N}"]),
        # the fraction of the N workers' time spent computing chunks (the rest:
        # task overhead, waiting, load imbalance); independent of how fast the
        # cores were, so it isolates the executor from a shared machine
        worker_utilisation=rows[f"cluster{N}"]["work"]["compute_s"] / (N * w[f"cluster{N}"]),
        cpu_share_1worker=rows["cluster1"]["work"]["cpu_share"],
        cpu_share_Nworkers=rows[f"cluster{N}"]["work"]["cpu_share"],
        speedup_vs_inprocess=w["inprocess"] / w[f"cluster{N}"],
        speedup_vs_1worker=w["cluster1"] / w[f"cluster{N}"],
        chunk_overhead_s_per_task=rows[f"cluster{N}"]["tiny"]["overhead_s_per_task"],
        chunk_overhead_s_per_task_1worker=rows["cluster1"]["tiny"]["overhead_s_per_task"],
        chunk_overhead_s_inprocess=(tiny_in["wall_s"] - tiny_in["compute_s"]) / res["problems"]["tiny"]["chunks"],
        members_per_s_per_worker=res["problems"]["work"]["members"] / (N * w[f"cluster{N}"]),
        member_steps_per_s_per_worker=res["problems"]["work"]["members"] * res["problems"]["work"]["steps_per_period"]
        * res["problems"]["work"]["periods"] / (N * w[f"cluster{N}"]),
        identical_archives=all(len(v) == 1 for v in hashes.values()),
    )
    res.update(runs=rows, summary=summary, loadavg_end=os.getloadavg())
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(res, indent=2) + "\n")
    shutil.rmtree(tmp, ignore_errors=True)
    print(json.dumps(summary, indent=2))
    print(f"wrote {a.out}")
    return 0 if summary["identical_archives"] else 1


if __name__ == "__main__":
    sys.exit(main())
