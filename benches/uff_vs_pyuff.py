#!/usr/bin/env python3
"""Times pyuff and modalkit reading the same ASCII UFF 58 file (4 x 2^18 single-precision
samples, written by modalkit into /tmp), best of 3 for pyuff and of 5 for modalkit.

    cargo build --release --example uff_read_time
    /work/venv/bin/python benches/uff_vs_pyuff.py

Prints both times and the ratio; quote `uptime` with them.
"""
import json
import pathlib
import subprocess
import time

import pyuff

assert pyuff.__version__ == "2.5.8", pyuff.__version__
ROOT = pathlib.Path(__file__).resolve().parent.parent
EXE = ROOT / "target" / "release" / "examples" / "uff_read_time"
PATH = "/tmp/uff_bench_ascii.uff"
N = 1 << 18

subprocess.run([str(EXE), "--write", PATH, str(N)], check=True)
best = float("inf")
for _ in range(3):
    t = time.perf_counter()
    sets = pyuff.UFF(PATH).read_sets()
    best = min(best, time.perf_counter() - t)
values = sum(len(s["data"]) for s in sets if s["type"] == 58)
assert values == 4 * N, values
mk = json.loads(subprocess.run([str(EXE), PATH], check=True, capture_output=True,
                               text=True).stdout)
assert mk["samples"] == 4 * N
size = pathlib.Path(PATH).stat().st_size
print(f"file {size / 1e6:.1f} MB, {4 * N} values")
print(f"pyuff    {best:.3f} s ({size / best / 1e6:.1f} MB/s)")
print(f"modalkit {mk['seconds']:.3f} s ({size / mk['seconds'] / 1e6:.1f} MB/s)")
print(f"ratio    {best / mk['seconds']:.1f}x")
