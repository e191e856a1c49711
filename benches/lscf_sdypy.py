"""One timed run of sdypy-EMA's Model.get_poles (LSCF) on the FRFs of
benches/support/lscf_frfs.rs (8 FRFs x 4000 lines, polynomial orders 2, 4, .., 100), for
benches/lscf_vs_sdypy.py: one warm-up call, then --reps N (default 5) timed calls; prints
`RESULT wall_ms=<median> cpu_ms=<mean>` (process CPU time, all threads).
Run: /work/venv/bin/python benches/lscf_sdypy.py --reps 5"""
import argparse
import time
from importlib.metadata import version

import numpy as np
from sdypy import EMA

ap = argparse.ArgumentParser()
ap.add_argument("--reps", type=int, default=5)
reps = ap.parse_args().reps

f = np.arange(4001) * 0.25            # sdypy drops the line at `upper`: 4000 lines remain
w = 2 * np.pi * f
h = np.zeros((8, len(f)), dtype=complex)
for r in range(10):
    fr = 60.0 + 90.0 * r
    wr, z = 2 * np.pi * fr, 0.01 + 0.002 * r
    phi = np.sin(np.arange(1, 9) * (r + 1) * np.pi / 9.0)
    h += np.outer(phi * phi[0], 1.0 / (wr ** 2 - w ** 2 + 2j * z * wr * w))


def run():
    m = EMA.Model(frf=h, freq=f, lower=0.0, upper=1000.0, pol_order_high=50,
                  frf_form="receptance")
    t0, c0 = time.perf_counter(), time.process_time()
    m.get_poles(method="lscf", show_progress=False)
    return time.perf_counter() - t0, time.process_time() - c0, m


run()
walls, cpus = [], []
for _ in range(reps):
    wall, cpu, m = run()
    walls.append(wall)
    cpus.append(cpu)
print(f"sdypy-EMA {version('sdypy-EMA')} get_poles lscf, 8 FRFs x {m.frf.shape[1]} lines, "
      f"orders 2..100 step 2: {reps} calls")
print(f"RESULT wall_ms={np.median(walls) * 1e3:.4f} cpu_ms={np.mean(cpus) * 1e3:.4f}")
