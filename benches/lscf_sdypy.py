"""Times sdypy-EMA's Model.get_poles (LSCF) on the same FRFs and orders as
`cargo bench --bench lscf` (8 FRFs x 4000 lines, polynomial orders 2, 4, .., 100), for a ratio.
Run: /work/venv/bin/python benches/lscf_sdypy.py"""
import resource
import time
from importlib.metadata import version

import numpy as np
from sdypy import EMA

f = np.arange(4001) * 0.25            # sdypy drops the line at `upper`: 4000 lines remain
w = 2 * np.pi * f
h = np.zeros((8, len(f)), dtype=complex)
for r in range(10):
    fr = 60.0 + 90.0 * r
    wr, z = 2 * np.pi * fr, 0.01 + 0.002 * r
    phi = np.sin(np.arange(1, 9) * (r + 1) * np.pi / 9.0)
    h += np.outer(phi * phi[0], 1.0 / (wr ** 2 - w ** 2 + 2j * z * wr * w))

times = []
for _ in range(5):
    m = EMA.Model(frf=h, freq=f, lower=0.0, upper=1000.0, pol_order_high=50,
                  frf_form="receptance")
    t0 = time.perf_counter()
    m.get_poles(method="lscf", show_progress=False)
    times.append(time.perf_counter() - t0)
print(f"sdypy-EMA {version('sdypy-EMA')} get_poles lscf, 8 FRFs x {m.frf.shape[1]} lines, "
      f"orders 2..100 step 2: best {min(times) * 1e3:.1f} ms, median {np.median(times) * 1e3:.1f} ms")
print(f"peak RSS {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")
