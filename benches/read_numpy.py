"""Times the `modalkit info` job in numpy/scipy on the benchmark files, for the ratio quoted in
docs/io.md. Run after `cargo bench --bench read` (which writes target/bench-data/):

    /work/venv/bin/python benches/read_numpy.py

Reads each file whole (scipy.io.wavfile.read, numpy.loadtxt), then min, max, mean, rms per
channel; prints wall time and frames per second. numpy 2, scipy 1.17.1.
"""

import pathlib
import time

import numpy as np
from scipy.io import wavfile

ROOT = pathlib.Path(__file__).resolve().parent.parent / "target" / "bench-data"


def stats(x):
    return x.min(axis=0), x.max(axis=0), x.mean(axis=0), np.sqrt((x * x).mean(axis=0))


def best_of(fn, repeats=3):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        frames = fn()
        best = min(best, time.perf_counter() - t0)
    return best, frames


def wav_job():
    fs, data = wavfile.read(ROOT / "pcm24-4ch-10M.wav")
    x = data.astype(np.float64) / 2**31  # scipy returns 24-bit as left-justified int32
    stats(x)
    return x.shape[0]


def csv_job():
    data = np.loadtxt(ROOT / "4ch-1M-rows.csv", delimiter=",", comments="#", skiprows=2)
    stats(data[:, 1:])
    return data.shape[0]


for name, job in [("wav pcm24 4ch 10M frames", wav_job), ("csv 4ch 1M rows", csv_job)]:
    seconds, frames = best_of(job, repeats=3 if "wav" in name else 1)
    print(f"{name}: {seconds:.3f} s, {frames / seconds / 1e6:.2f} M frames/s")
