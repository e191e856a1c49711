"""Benchmark (not a test): modalkit.psd against scipy.signal.welch on the same arrays in the
same process, in paired, alternating runs.

One command (from the repository root, in a venv with modalkit, numpy and scipy installed):

    python python/bench/psd_vs_scipy.py

Options: --pairs 5 (runs per side), --log2n 25 (the long array), --calls 20000 (calls per run
on the 1024-sample array), --skip-long (only the per-call part).

Two parts:
1. Per call, 1024 float64 samples, nperseg 1024 (one segment, so the call is mostly overhead):
   modalkit.psd, the native call alone (modalkit._modalkit.psd, without the Python wrapper's
   checks and result object) and scipy.signal.welch, each run `--calls` times in a row.
2. One 2^log2n-sample float64 array, nperseg 4096: modalkit.psd against scipy.signal.welch.

Each part runs its sides in `--pairs` rounds, the order alternating from round to round, and
prints per side the median wall time and CPU time (process CPU: modalkit's FFT threads count)
with every run's figure, and the median of the per-round ratios. `uptime` is printed before
and after: on a shared machine the figures depend on the load. ModalkitWarning is ignored (the
one-segment record warns `few-averages` on every call).
"""

import argparse
import statistics
import subprocess
import time
import warnings

import numpy as np
import scipy
import scipy.signal as ss

import modalkit
from modalkit import _modalkit


def uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        import os

        return f"load average {os.getloadavg()}"


def timed(fn):
    c0, t0 = time.process_time(), time.perf_counter()
    fn()
    return time.perf_counter() - t0, time.process_time() - c0


def rounds(sides, pairs):
    """Runs every side once per round, the order reversed on every other round; returns per
    side the lists of wall and CPU times."""
    names = list(sides)
    wall = {n: [] for n in names}
    cpu = {n: [] for n in names}
    for r in range(pairs):
        for n in names if r % 2 == 0 else reversed(names):
            w, c = timed(sides[n])
            wall[n].append(w)
            cpu[n].append(c)
    return wall, cpu


def report(title, wall, cpu, scale, unit, reference):
    print(title)
    for n in wall:
        runs = ", ".join(f"{w * scale:.1f}" for w in wall[n])
        print(
            f"  {n:<28} wall median {statistics.median(wall[n]) * scale:10.2f} {unit}, "
            f"CPU median {statistics.median(cpu[n]) * scale:10.2f} {unit}   (wall runs: {runs})"
        )
    for n in wall:
        if n == reference:
            continue
        ratios = [b / a for a, b in zip(wall[n], wall[reference])]
        print(f"  {reference} / {n}: median per-round wall ratio {statistics.median(ratios):.1f}x")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=5)
    ap.add_argument("--log2n", type=int, default=25)
    ap.add_argument("--calls", type=int, default=20000)
    ap.add_argument("--skip-long", action="store_true")
    args = ap.parse_args()
    warnings.simplefilter("ignore", modalkit.ModalkitWarning)
    print(f"uptime before: {uptime()}")
    print(f"modalkit {modalkit.__version__}, numpy {np.__version__}, scipy {scipy.__version__}")

    # Part 1: per call on 1024 samples.
    fs = 1000.0
    small = np.random.default_rng(1).standard_normal(1024)
    row = small.reshape(1, -1)
    r = modalkit.psd(small, fs, nperseg=1024)
    f, p = ss.welch(small, fs, nperseg=1024)
    assert np.allclose(r.frequency_hz, f) and np.max(np.abs(r.psd - p)) <= 1e-9 * np.max(p)
    n = args.calls

    def many(fn):
        def run():
            for _ in range(n):
                fn()

        return run

    calls = {
        "modalkit.psd": lambda: modalkit.psd(small, fs, nperseg=1024),
        "native call alone": lambda: _modalkit.psd(
            row, fs, ["x"], [""], 1024, None, None, "hann", "constant", "density", "mean", False
        ),
        "scipy.signal.welch": lambda: ss.welch(small, fs, nperseg=1024),
    }
    for fn in calls.values():  # warm-up (plans, caches, imports)
        for _ in range(200):
            fn()
    wall, cpu = rounds({k: many(fn) for k, fn in calls.items()}, args.pairs)
    report(
        f"1024 samples, nperseg 1024, {n} calls per run: time per call",
        {k: [x / n for x in v] for k, v in wall.items()},
        {k: [x / n for x in v] for k, v in cpu.items()},
        1e6, "us", "scipy.signal.welch",
    )

    # Part 2: one long array.
    if not args.skip_long:
        x = np.random.default_rng(0).standard_normal(1 << args.log2n)
        kw = dict(nperseg=4096)
        r = modalkit.psd(x, 51200.0, **kw)
        f, p = ss.welch(x, 51200.0, **kw)
        err = np.max(np.abs(r.psd - p)) / np.max(p)
        del r, f, p
        sides = {
            "modalkit.psd": lambda: modalkit.psd(x, 51200.0, **kw),
            "scipy.signal.welch": lambda: ss.welch(x, 51200.0, **kw),
        }
        wall, cpu = rounds(sides, args.pairs)
        report(
            f"2^{args.log2n} samples, nperseg 4096 (max difference {err:.1e} of the largest "
            f"value): time per call",
            wall, cpu, 1.0, "s", "scipy.signal.welch",
        )
    print(f"uptime after: {uptime()}")


if __name__ == "__main__":
    main()
