#!/usr/bin/env python3
"""Helper for psd_vs_scipy.sh: writes the benchmark WAVs and runs scipy's side of the job.

    psd_vs_scipy.py gen OUT.wav SAMPLES CHANNELS     float32 WAV of white noise + a tone
    psd_vs_scipy.py welch IN.wav NPERSEG             scipy.io.wavfile.read + scipy.signal.welch
    psd_vs_scipy.py csd IN.wav NPERSEG               all auto + cross spectra (scipy.signal.csd)
    psd_vs_scipy.py time CMD [ARGS...]               runs CMD (stdout discarded), prints
                                                     "wall_s cpu_s max_rss_kib"

The `welch`/`csd` modes print one line `read_s=... compute_s=... peak_hz=...` so the shell
script can quote the in-process time besides the process wall time.
"""
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy.io.wavfile
import scipy.signal as sig

FS = 51200
SEED = 7


def gen(path, samples, channels):
    rng = np.random.default_rng(SEED)
    t = np.arange(samples) / FS
    data = np.empty((samples, channels), dtype=np.float32)
    for c in range(channels):
        tone = 0.3 * np.sin(2 * np.pi * (1000.0 + 250.0 * c) * t)
        data[:, c] = (0.1 * rng.standard_normal(samples) + tone).astype(np.float32)
    scipy.io.wavfile.write(path, FS, data if channels > 1 else data[:, 0])


def run(path, nperseg, cross):
    t0 = time.perf_counter()
    fs, data = scipy.io.wavfile.read(path)
    t1 = time.perf_counter()
    # float64, as modalkit computes (scipy would otherwise return float32-precision results).
    x = data.astype(np.float64)
    kw = dict(fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2)
    if not cross:
        f, p = sig.welch(x, axis=0, **kw)
        peak = f[np.argmax(p if p.ndim == 1 else p[:, 0])]
    else:
        n = x.shape[1]
        for i in range(n):
            for j in range(i, n):
                f, p = sig.csd(x[:, i], x[:, j], **kw)
        peak = f[np.argmax(np.abs(p))]
    t2 = time.perf_counter()
    print(f"read_s={t1 - t0:.3f} compute_s={t2 - t1:.3f} peak_hz={peak:.2f}")


def timed(cmd):
    """Wall time from just before the fork to the child's exit (perf_counter, finer than
    /usr/bin/time's 10 ms) and CPU time (user + system, from wait4's rusage) of the command;
    its peak RSS from /usr/bin/time, which runs it (the RSS of a child forked from this Python
    process would count Python's own pages). The same measurement for either side's command."""
    with tempfile.NamedTemporaryFile("r") as rss:
        t0 = time.perf_counter()
        child = subprocess.Popen(
            ["/usr/bin/time", "-f", "%M", "-o", rss.name, *cmd], stdout=subprocess.DEVNULL
        )
        _, status, ru = os.wait4(child.pid, 0)
        wall = time.perf_counter() - t0
        if os.waitstatus_to_exitcode(status) != 0:
            sys.exit(f"failed ({status}): {' '.join(cmd)}")
        max_rss_kib = int(rss.read().split()[-1])
    print(f"{wall:.4f} {ru.ru_utime + ru.ru_stime:.4f} {max_rss_kib}")


if __name__ == "__main__":
    mode = sys.argv[1]
    if mode == "gen":
        gen(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))
    elif mode == "time":
        timed(sys.argv[2:])
    elif mode in ("welch", "csd"):
        run(sys.argv[2], int(sys.argv[3]), cross=(mode == "csd"))
    else:
        sys.exit(f"unknown mode {mode}")
