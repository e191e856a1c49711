"""One timed run of pyOMA2's SSI-cov on the real 4-channel record (40 block rows, orders
2..80 step 2; reading the WAV, the setup and run_all, no mode extraction), for
benches/oma_vs_pyoma2.py: one warm-up call, then --reps N (default 1) timed calls; prints
`RESULT wall_ms=<median> cpu_ms=<mean>` (process CPU time, all threads).
Run: /work/venv/bin/python benches/ssi_pyoma2.py --reps 1"""
import argparse
import logging
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from oma_vs_pyoma2 import REAL, read_float_wav  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--reps", type=int, default=1)
reps = ap.parse_args().reps

from pyoma2.algorithms import SSI  # noqa: E402
from pyoma2.setup import SingleSetup  # noqa: E402

logging.disable(logging.WARNING)


def pyoma():
    x, fs = read_float_wav(REAL)
    setup = SingleSetup(x, fs=fs)
    setup.add_algorithms(SSI(name="SSI", br=40, method="cov", ordmin=2, ordmax=80, step=2))
    setup.run_all()


pyoma()
walls, cpus = [], []
for _ in range(reps):
    t0, c0 = time.perf_counter(), time.process_time()
    pyoma()
    walls.append(time.perf_counter() - t0)
    cpus.append(time.process_time() - c0)
print(f"pyOMA2 SSI-cov, real 4-channel record, 40 block rows, orders 2..80 step 2: {reps} calls")
print(f"RESULT wall_ms={np.median(walls) * 1e3:.4f} cpu_ms={np.mean(cpus) * 1e3:.4f}")
