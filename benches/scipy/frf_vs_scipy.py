#!/usr/bin/env python3
"""Times the FRF job of benches/frf.rs in scipy, on the same machine, for the ratio in docs/frf.md.

The job: a continuous hammer record, 1 force + 8 responses, 20 hits, one frame of 65536
samples per hit; H1 = sum conj(F) X / sum |F|^2 and coherence for every response.

    /work/venv/bin/python benches/scipy/frf_vs_scipy.py [--wav /tmp/frf_bench.wav]

Writes the record as a 32-bit float WAV (so `modalkit frf` can run the same job end to end:
the command is printed), then times in Python:
  1. scipy.signal: per hit and output, csd(f, x) and welch(f), welch(x) with a boxcar window of
     the frame length (what a scipy user writes), hit detection with numpy;
  2. numpy: one rfft per channel per hit, accumulated (the fastest plain-numpy way).
Each timing includes reading the WAV (scipy.io.wavfile) and finding the hits.

    frf_vs_scipy.py --run scipy|numpy --wav IN.wav

runs one job once on an existing WAV and prints `job_wall_s=... job_cpu_s=... hits=...` (the
paired benchmark, benches/scipy/frf_paired.py, times this as a child process).
"""
import argparse
import time

import numpy as np
import scipy
import scipy.io.wavfile
import scipy.signal as sig

FS = 51200
HITS = 20
FRAME = 65536
OUTPUTS = 8
PRE = 655          # 1 % pre-trigger, as modalkit's default
TAIL = 1000        # quiet samples after the last frame
MODES_HZ = [(180.0, 0.01), (730.0, 0.008), (2100.0, 0.005)]


def make_record(seed=1):
    rng = np.random.default_rng(seed)
    n = HITS * FRAME + TAIL
    t = np.arange(n) / FS
    force = 0.001 * rng.standard_normal(n)
    resp = 0.0005 * rng.standard_normal((OUTPUTS, n))
    width = int(0.001 * FS)
    pulse = np.sin(np.pi * (np.arange(width) + 0.5) / width)
    for h in range(HITS):
        at = h * FRAME + PRE + 1
        amp = 100.0 * (1.0 + 0.1 * np.sin(h))
        force[at:at + width] += amp * pulse
        tt = t[at:(h + 1) * FRAME] - t[at]
        for o in range(OUTPUTS):
            for k, (fn, z) in enumerate(MODES_HZ):
                wn = 2 * np.pi * fn
                shape = np.cos((o + 1) * (k + 1) * 0.3)
                resp[o, at:(h + 1) * FRAME] += amp * 1e-2 * shape * np.exp(-z * wn * tt) * np.sin(wn * tt)
    return np.vstack([force, resp]).astype(np.float32)


def find_hits(force):
    base = np.median(force)
    sigma = 1.4826 * np.median(np.abs(force - base))
    above = np.flatnonzero(force - base > 10 * sigma)
    starts = [above[0]]
    for i in above[1:]:
        if i - starts[-1] >= FRAME:
            starts.append(i)
    return [max(0, s - PRE) for s in starts]


def job_scipy(path):
    fs, data = scipy.io.wavfile.read(path)
    data = data.T.astype(np.float64)
    f = data[0]
    starts = find_hits(f)
    kw = dict(fs=fs, window="boxcar", nperseg=FRAME, detrend=False)
    gff = 0.0
    gfx = [0.0] * OUTPUTS
    gxx = [0.0] * OUTPUTS
    for s in starts:
        fr = f[s:s + FRAME]
        gff = gff + sig.welch(fr, **kw)[1]
        for o in range(OUTPUTS):
            xr = data[o + 1, s:s + FRAME]
            gfx[o] = gfx[o] + sig.csd(fr, xr, **kw)[1]
            gxx[o] = gxx[o] + sig.welch(xr, **kw)[1]
    h1 = [g / gff for g in gfx]
    coh = [np.abs(g) ** 2 / (gff * x) for g, x in zip(gfx, gxx)]
    return len(starts), h1, coh


def job_numpy(path):
    fs, data = scipy.io.wavfile.read(path)
    data = data.T.astype(np.float64)
    starts = find_hits(data[0])
    nb = FRAME // 2 + 1
    gff = np.zeros(nb)
    gfx = np.zeros((OUTPUTS, nb), complex)
    gxx = np.zeros((OUTPUTS, nb))
    for s in starts:
        spec = np.fft.rfft(data[:, s:s + FRAME], axis=1)
        F = spec[0]
        gff += np.abs(F) ** 2
        gfx += np.conj(F) * spec[1:]
        gxx += np.abs(spec[1:]) ** 2
    return len(starts), gfx / gff, np.abs(gfx) ** 2 / (gff * gxx)


def best_of(fn, path, repeat):
    """Best wall and best CPU (process) time of `repeat` runs: the machine is shared, so the
    CPU time is the fairer figure to compare with `time modalkit ...` user time."""
    walls, cpus = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn(path)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return (min(walls), min(cpus)), out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--wav", default="/tmp/frf_bench.wav")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--run", choices=["scipy", "numpy"],
                    help="run this job once on the existing --wav and print its times")
    a = ap.parse_args()
    if a.run:
        job = job_scipy if a.run == "scipy" else job_numpy
        (w, c), (n, _, _) = best_of(job, a.wav, 1)
        print(f"job_wall_s={w:.4f} job_cpu_s={c:.4f} hits={n}")
        return
    rec = make_record()
    scipy.io.wavfile.write(a.wav, FS, rec.T)
    print(f"numpy {np.__version__}, scipy {scipy.__version__}; wrote {a.wav}: "
          f"{rec.shape[0]} channels x {rec.shape[1]} samples at {FS} Hz")
    (w_sp, c_sp), (n_sp, _, _) = best_of(job_scipy, a.wav, a.repeat)
    (w_np, c_np), (n_np, _, _) = best_of(job_numpy, a.wav, a.repeat)
    print(f"scipy.signal csd/welch per hit: {w_sp:.3f} s wall, {c_sp:.3f} s CPU ({n_sp} hits), "
          f"best of {a.repeat}")
    print(f"numpy rfft per hit:             {w_np:.3f} s wall, {c_np:.3f} s CPU ({n_np} hits), "
          f"best of {a.repeat}")
    cmd = (f"modalkit frf {a.wav} --input 1 --output 2,3,4,5,6,7,8,9 --frame {FRAME / FS} "
           f"--pretrigger {PRE / FS}")
    print("modalkit, the same job end to end (reads the WAV, finds the hits, H1/H2/coherence of "
          "8 outputs, sampling checks, text summary):")
    print(f"  {cmd}")
    print("and writing the FRFs as CSV as well (the scipy job writes nothing):")
    print(f"  {cmd} --out /tmp/frf_bench_out.csv --force")


if __name__ == "__main__":
    main()
