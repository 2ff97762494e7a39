"""Instruction mix of the lane kernel's machine code (spur000, 8 lanes, 128 steps per period).

    python benchmarks/lane_asm.py [--lanes 8] [--keep DIR]
    PYTHONPATH=/path/to/other/checkout python benchmarks/lane_asm.py   # another engine

Compiles the lane kernel once with Taichi's ``print_kernel_asm`` (offline cache off) and
counts, in the assembly of the kernel's body, the instructions of each kind: 512-bit (zmm)
vector instructions, scalar double ones (``*sd``), the NaN-ordering compares that
``ti.min``/``ti.max`` lower to (``vcmpunord*``/``vcmpord*``), and stack traffic. There are no
hardware counters on the shared machine (a VM), so this static count, the assembly itself
(``--keep DIR``) and the timings of ``crossing_cost.py`` are how the cost of the step is
explained (docs/engine.md, "Where the time goes").
"""
import argparse
import collections
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

if "PYTHONPATH" not in os.environ:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

N = 128


def mix(instr):
    ops = collections.Counter(ln.split()[0] for ln in instr)
    return dict(instructions=len(instr), zmm=sum("zmm" in ln for ln in instr),
                scalar_sd=sum(v for k, v in ops.items() if k.endswith("sd")),
                nan_ordering=sum(v for k, v in ops.items() if k.startswith(("vcmpunord", "vcmpord"))),
                stack=sum("(%rsp)" in ln for ln in instr))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--lanes", type=int, default=8)
    ap.add_argument("--keep", default="", help="folder for the .s file (default: a temporary one)")
    a = ap.parse_args(argv)
    out = Path(a.keep or tempfile.mkdtemp())
    out.mkdir(parents=True, exist_ok=True)
    os.chdir(out)  # Taichi writes the assembly to the working directory
    import gearti.kernels as K

    K.init(1, offline_cache=False, print_kernel_asm=True)  # the assembly printer on, one thread
    from gearti.integrate import Scheme
    from gearti.kernels.lanes import run_ensemble_lanes
    from gearti.models import get_model

    m = get_model("spur000")
    P = m.pack(dict(w=np.array([0.5, 1.0]), kc1=0.1, D=0.2, Fm=0.1, E=0.2, xi=0.05))
    x0 = np.column_stack([np.full(2 * a.lanes, 0.3), np.zeros(2 * a.lanes)])
    run_ensemble_lanes(m, P, x0, Scheme(steps_per_period=N, transient=1, record=1),
                       point_index=np.repeat([0, 1], a.lanes), lanes=a.lanes)
    files = sorted(out.glob("taichi_kernel_cpu_*asm*.s"), key=lambda f: f.stat().st_size)
    lines = files[-1].read_text().split("\n")
    whole = mix([ln for ln in lines if ln.startswith("\t") and not ln.strip().startswith(".")])
    import gearti

    print(f"engine {Path(gearti.__file__).resolve().parents[1]}, {a.lanes} lanes, assembly {files[-1]}")
    print("  ".join(f"{k} {v}" for k, v in whole.items()))


if __name__ == "__main__":
    main()
