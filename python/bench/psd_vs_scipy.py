"""Benchmark (not a test): modalkit.psd against scipy.signal.welch on the same array in the
same process, and modalkit's per-call overhead on a 1024-sample array.

    python python/bench/psd_vs_scipy.py [--log2n 25] [--repeat 3]

Prints the machine load (os.getloadavg) beside the figures: the ratio depends on it.
"""

import argparse
import os
import time

import numpy as np
import scipy.signal as ss

import modalkit


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--log2n", type=int, default=25)
    ap.add_argument("--nperseg", type=int, default=4096)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    print(f"load average before: {os.getloadavg()}")
    x = np.random.default_rng(0).standard_normal(1 << args.log2n)
    kw = dict(nperseg=args.nperseg)
    r = modalkit.psd(x, 51200.0, **kw)
    f, p = ss.welch(x, 51200.0, **kw)
    err = np.max(np.abs(r.psd - p)) / np.max(p)
    t_mk = best(lambda: modalkit.psd(x, 51200.0, **kw), args.repeat)
    t_sp = best(lambda: ss.welch(x, 51200.0, **kw), args.repeat)
    print(f"2^{args.log2n} float64 samples, nperseg {args.nperseg}: modalkit.psd {t_mk:.3f} s, "
          f"scipy.signal.welch {t_sp:.3f} s, ratio {t_sp / t_mk:.1f}x (max rel. difference {err:.1e})")

    small = np.random.default_rng(1).standard_normal(1024)
    import warnings

    warnings.simplefilter("ignore", modalkit.ModalkitWarning)
    n = 20_000
    for _ in range(1000):
        modalkit.psd(small, 1000.0, nperseg=1024)
    t0 = time.perf_counter()
    for _ in range(n):
        modalkit.psd(small, 1000.0, nperseg=1024)
    per_call = (time.perf_counter() - t0) / n
    t0 = time.perf_counter()
    for _ in range(n):
        ss.welch(small, 1000.0, nperseg=1024)
    per_call_sp = (time.perf_counter() - t0) / n
    print(f"1024 samples (one segment): modalkit.psd {per_call * 1e6:.1f} us per call "
          f"(scipy.signal.welch {per_call_sp * 1e6:.1f} us)")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
