"""Cold compile time of gearti kernels: the first call of a kernel, Taichi's offline cache off.

    python benchmarks/compile_time.py                      # the default table
    python benchmarks/compile_time.py spur000:t1 helical002:tn planetary_full4:t1
    PYTHONPATH=/path/to/old/checkout python benchmarks/compile_time.py spur000:t0   # another engine
    python benchmarks/compile_time.py --light planetary001:t1 helical002:t1   # light against full kernels
    python benchmarks/compile_time.py --reps 3 --engines /tmp/old,/work/main planetary001p:t1   # A/B, alternating

``--light``: each case twice, its kernel compiled light and full (``GEARTI_COMPILE=light`` / ``full``),
each followed by a timed run of 512 members x 64 steps x 20 periods on the same
kernel (best of 3, CPU time, one thread): what a light compile saves and what it costs to run.

``--warm``: each case twice with Taichi's offline cache on, in a fresh folder: the first call
compiles and fills the cache (cold), the second loads the kernel from it (warm), as a second
sweep of the same (model, scheme) in a new process does.

``--reps R``: every case R times, then its minimum and median (the machines are shared: the
minimum is the figure the load disturbs least). ``--engines P1,P2``: each repetition runs the
case with PYTHONPATH=P1, then P2 (two checkouts), so both see the same drift.

Each case runs in a fresh process (GEARTI_TI_CACHE=0, one thread) with a one-member, two-period
ensemble; the time of that first call (imports excluded) is the compile plus a negligible run. A case is MODEL:KERNEL with KERNEL
``t0`` / ``t1`` / ``tn`` (one member per thread, no tangent / one tangent / the full n x n tangent)
or ``lanes8`` (the 8-lane kernel); ``planetary_fullN`` is the phased, unregistered planetary model
with N planets. Prints one line per case.
"""
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile

DEFAULT = ["spur000:t0", "spur000:t1", "spur000:lanes8", "multistate003:t1", "bearing004:t1"]

CASE = r"""
import resource, sys, time, numpy as np
from gearti.integrate import Scheme
name, kernel = sys.argv[1], sys.argv[2]
if name.startswith("planetary_full"):
    from gearti.models.planetary001 import planetary_full
    m = planetary_full(int(name[len("planetary_full"):]), verification=True)
else:
    from gearti.models import get_model
    m = get_model(name)
P = m.pack(m.defaults())[None]
x0 = np.array([[0.5, 0.0]]) if m.n_state == 2 else np.full((1, m.n_state), 0.01)
if name.startswith("planetary_full"):
    x0 = np.zeros((1, m.n_state)); x0[0, : m.n_state // 2] = 0.3
mode = sys.argv[3] if len(sys.argv) > 3 else "auto"
if mode != "auto":
    import os
    os.environ["GEARTI_COMPILE"] = mode
t = time.perf_counter()
if kernel == "lanes8":
    from gearti.kernels.lanes import run_ensemble_lanes
    run_ensemble_lanes(m, P, x0, Scheme(steps_per_period=64, transient=1, record=1), lanes=8)
else:
    from gearti.kernels.ensemble import run_ensemble
    nt = {"t0": 0, "t1": 1, "tn": m.n_state}[kernel]
    run_ensemble(m, P, x0, Scheme(steps_per_period=64, transient=1, record=1, tangent=nt), lanes=0)
print("SECONDS", time.perf_counter() - t)
if mode != "auto" and kernel != "lanes8":
    rng = np.random.default_rng(0)
    X = np.repeat(x0, 512, axis=0) * (1.0 + 0.01 * rng.standard_normal((512, m.n_state)))
    best = 1e9
    for _ in range(3):
        r0 = resource.getrusage(resource.RUSAGE_SELF)
        run_ensemble(m, np.repeat(P, 512, axis=0), X, Scheme(steps_per_period=64, transient=10, record=10, tangent=nt),
                     lanes=0)
        r1 = resource.getrusage(resource.RUSAGE_SELF)
        best = min(best, r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime)
    print("RUN", best)
"""


def _child_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _options(args):
    """``--light``, ``--warm``, ``--reps R``, ``--engines P1,P2``; the rest are cases."""
    light, warm, reps, engines, cases = False, False, 1, [None], []
    it = iter(args)
    for a in it:
        if a in ("--reps", "--engines"):
            v = next(it, None)
            if v is None:
                raise SystemExit(f"{a} needs a value")
            if a == "--reps":
                reps = int(v)
                if reps < 1:
                    raise SystemExit(f"--reps = {reps}: at least 1")
            else:
                parts = [e for e in v.split(",") if e.strip()]
                if not parts:
                    raise SystemExit("--engines: one or more checkout paths, comma-separated")
                engines = [os.path.abspath(e) for e in parts]  # the children run elsewhere
        elif a == "--light":
            light = True
        elif a == "--warm":
            warm = True
        else:
            cases.append(a)
    if light and warm:
        raise SystemExit("--light and --warm: one at a time")
    return light, warm, reps, engines, cases or DEFAULT


def main(argv=None):
    light, warm, reps, engines, cases = _options(list(argv if argv is not None else sys.argv[1:]))
    base = dict(os.environ, GEARTI_TI_CACHE="0", GEARTI_THREADS="1")
    if base.get("PYTHONPATH"):  # absolute: the children run in another folder
        base["PYTHONPATH"] = os.pathsep.join(os.path.abspath(e) for e in base["PYTHONPATH"].split(os.pathsep) if e)
    # children run outside the repository, so that PYTHONPATH (or --engines) picks the gearti
    # they import: `python -c` puts the current folder first on sys.path
    cwd = tempfile.mkdtemp(prefix="gearti_compile_time_")
    for case in cases:
        name, _, kernel = case.partition(":")
        if kernel not in ("t0", "t1", "tn", "lanes8"):
            raise SystemExit(f"case {case!r}: KERNEL must be one of t0, t1, tn, lanes8")
        times = {}
        for _rep in range(reps):
            for eng in engines:  # engines alternate within a repetition: the machine's drift hits both
                env = dict(base, PYTHONPATH=eng) if eng else base
                cache = None
                if warm:  # Taichi's offline cache on, in a fresh folder: the first call fills it
                    cache = tempfile.mkdtemp(dir=cwd)
                    env = dict(env, GEARTI_TI_CACHE="1", TI_OFFLINE_CACHE_FILE_PATH=cache)
                for mode in (("light", "full") if light else ("cold", "warm") if warm else ("auto",)):
                    c0 = _child_cpu()
                    r = subprocess.run([sys.executable, "-c", CASE, name, kernel, mode if light else "auto"], env=env, cwd=cwd,
                                       capture_output=True, text=True)
                    secs = [float(ln.split()[1]) for ln in r.stdout.splitlines() if ln.startswith("SECONDS ")]
                    run = [float(ln.split()[1]) for ln in r.stdout.splitlines() if ln.startswith("RUN ")]
                    label = case + (f" [{eng}]" if eng else "")
                    if r.returncode != 0 or not secs:
                        print(f"{label:24s} FAILED: {(r.stderr.strip().splitlines() or ['?'])[-1]}", flush=True)
                        if warm:
                            break  # no cold call, no warm one
                        continue
                    times.setdefault((eng, mode), []).append(secs[0])
                    extra = f", {mode}: run {run[0]:.3f} s CPU, process {_child_cpu() - c0:.1f} s CPU" if run else (
                        f", {mode}" if warm else "")
                    print(f"{label:24s} {secs[0]:7.1f} s  (first call, import excluded; "
                          f"load {os.getloadavg()[0]:.1f}{extra})", flush=True)
                if cache:
                    shutil.rmtree(cache, ignore_errors=True)
        if reps > 1:
            for (eng, mode), v in times.items():
                print(f"{case:24s} {eng or '':s} {mode}: min {min(v):.1f} s, median {statistics.median(v):.1f} s "
                      f"of {len(v)}", flush=True)

    shutil.rmtree(cwd, ignore_errors=True)


if __name__ == "__main__":
    main()
