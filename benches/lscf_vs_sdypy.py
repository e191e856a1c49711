#!/usr/bin/env python3
"""LSCF speed against sdypy-EMA, in paired alternating runs on one machine (issue 17's target:
poles and stabilization at orders 2..100 on 8 FRFs x 4000 lines, at least 20x faster than
sdypy-EMA's get_poles on the same FRFs and orders). One command from the crate root:

    /work/venv/bin/python benches/lscf_vs_sdypy.py [--pairs 5] [--no-build]

It builds examples/lscf_speed.rs (release), then runs it and benches/lscf_sdypy.py alternately,
5 pairs: modalkit 40 calls and sdypy 5 calls per run, each after one warm-up call, each run
under /usr/bin/time -v. Prints every run, the median wall and CPU time per call (CPU: the
process, all threads), the peak RSS of each process, the ratio sdypy / modalkit, and `uptime`
before and after. modalkit runs as `lscf` does (two threads where the machine has two cores;
sdypy's BLAS uses them too); then, for the record, 5 more pairs compare modalkit on one thread
(`--threads 1`, the same poles bit for bit) with the default.
"""
import argparse
import pathlib
import subprocess
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import pairs  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent

ap = argparse.ArgumentParser()
ap.add_argument("--pairs", type=int, default=5)
ap.add_argument("--no-build", action="store_true")
a = ap.parse_args()
if not a.no_build:
    subprocess.run(["cargo", "build", "--release", "--example", "lscf_speed"], cwd=ROOT, check=True)
mk = [str(ROOT / "target/release/examples/lscf_speed"), "--reps", "40"]
py = [sys.executable, str(ROOT / "benches/lscf_sdypy.py"), "--reps", "5"]
print("LSCF poles (+ stabilization in modalkit), 8 FRFs x 4000 lines, orders 2..100 step 2")
pairs.compare("modalkit", mk, "sdypy-EMA", py, pairs=a.pairs)
print("modalkit on one thread against the default")
pairs.compare("default", mk, "1 thread", mk + ["--threads", "1"], pairs=a.pairs)
