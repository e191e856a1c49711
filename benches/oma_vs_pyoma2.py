#!/usr/bin/env python3
"""Times SSI-cov in modalkit and pyOMA2 on the same record with the same settings, and FDD
on a long multi-channel record (peak memory), in one run on one machine. One command from the
crate root (it builds the release binary first unless --no-build):

    /work/venv/bin/python benches/oma_vs_pyoma2.py [--pairs 5] [--no-build] [--skip-long]
        [--modalkit target/release/modalkit] [--long-minutes 60] [--long-channels 8]

1. SSI-cov on tests/data/real/pyuff_operational_4ch/operational_4ch.wav (4 channels,
   222,400 samples), 40 block rows, orders 2..80 step 2: pyOMA2's SSI (method `cov`,
   run only, no mode extraction; benches/ssi_pyoma2.py, timed inside Python after a warm-up
   call) against the whole `modalkit oma --method ssi --block-rows 40 --orders 2:80 --json`
   process (which also starts, reads the file, clusters and computes the s1 background).
   Paired alternating runs (benches/pairs.py): median wall and CPU time, peak RSS, ratio.
2. FDD on a generated 8-channel float32 WAV (default 1 hour at 200 Hz) written to /tmp:
   `modalkit oma --method fdd` under /usr/bin/time -v, peak RSS quoted, and again on a record
   a quarter as long to show that the peak memory does not grow with the length.
Prints the figures and `uptime` (the load matters on a shared machine).
"""
import argparse
import os
import pathlib
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import pairs  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
REAL = ROOT / "tests/data/real/pyuff_operational_4ch/operational_4ch.wav"


def read_float_wav(path):
    raw = path.read_bytes()
    pos, fmt = 12, None
    while pos < len(raw):
        cid = raw[pos:pos + 4]
        size = int.from_bytes(raw[pos + 4:pos + 8], "little")
        body = raw[pos + 8:pos + 8 + size]
        if cid == b"fmt ":
            fmt = (int.from_bytes(body[2:4], "little"), int.from_bytes(body[4:8], "little"))
        if cid == b"data":
            nch, fs = fmt
            return np.frombuffer(body, dtype="<f4").reshape(-1, nch).astype(np.float64), fs
        pos += 8 + size + (size & 1)
    raise ValueError("no data chunk")


def write_long_wav(path, minutes, channels, fs=200, seed=7):
    """Band-limited random channels with a few shared resonances, streamed to disk."""
    n = int(minutes * 60 * fs)
    rng = np.random.default_rng(seed)
    block = 1 << 18
    data_bytes = n * channels * 4
    with open(path, "wb") as f:
        f.write(b"RIFF" + (4 + 26 + 12 + 8 + data_bytes).to_bytes(4, "little") + b"WAVE")
        f.write(b"fmt " + (18).to_bytes(4, "little") + (3).to_bytes(2, "little"))
        f.write(channels.to_bytes(2, "little") + int(fs).to_bytes(4, "little"))
        f.write((int(fs) * 4 * channels).to_bytes(4, "little") + (4 * channels).to_bytes(2, "little"))
        f.write((32).to_bytes(2, "little") + (0).to_bytes(2, "little"))
        f.write(b"fact" + (4).to_bytes(4, "little") + n.to_bytes(4, "little"))
        f.write(b"data" + data_bytes.to_bytes(4, "little"))
        t0 = 0
        mix = rng.standard_normal((3, channels))
        while t0 < n:
            m = min(block, n - t0)
            t = (t0 + np.arange(m)) / fs
            modes = np.stack([np.sin(2 * np.pi * f0 * t + rng.uniform(0, 6)) * (1 + 0.3 * rng.standard_normal(m))
                              for f0 in (3.1, 7.7, 12.4)])
            x = modes.T @ mix + 0.5 * rng.standard_normal((m, channels))
            f.write(x.astype("<f4").tobytes())
            t0 += m
    return n


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--modalkit", default=str(ROOT / "target/release/modalkit"))
    ap.add_argument("--long-minutes", type=float, default=60.0)
    ap.add_argument("--long-channels", type=int, default=8)
    ap.add_argument("--skip-long", action="store_true")
    ap.add_argument("--pairs", type=int, default=5)
    ap.add_argument("--no-build", action="store_true")
    a = ap.parse_args()
    mk = a.modalkit

    if not a.no_build and a.modalkit == str(ROOT / "target/release/modalkit"):
        subprocess.run(["cargo", "build", "--release", "--bin", "modalkit"], cwd=ROOT, check=True)
    print("SSI-cov, real 4-channel record, 40 block rows, orders 2..80 step 2")
    pairs.compare(
        "modalkit",
        [mk, "oma", str(REAL), "--method", "ssi", "--block-rows", "40", "--orders", "2:80", "--json"],
        "pyOMA2",
        [sys.executable, str(ROOT / "benches/ssi_pyoma2.py"), "--reps", "1"],
        pairs=a.pairs,
    )

    if a.skip_long:
        return
    for minutes in (a.long_minutes / 4, a.long_minutes):
        path = pathlib.Path(f"/tmp/oma_long_{int(minutes)}min_{a.long_channels}ch.wav")
        if not path.exists():
            write_long_wav(path, minutes, a.long_channels)
        r = subprocess.run(["/usr/bin/time", "-v", mk, "oma", str(path), "--method", "fdd",
                            "--nperseg", "4096", "--json"], capture_output=True, text=True)
        rss = [l for l in r.stderr.splitlines() if "Maximum resident" in l]
        wall = [l for l in r.stderr.splitlines() if "Elapsed (wall" in l]
        size = path.stat().st_size / 2**20
        print(f"FDD, {minutes:.0f} min x {a.long_channels} channels at 200 Hz ({size:.0f} MiB): "
              f"{rss[0].strip() if rss else '?'}; {wall[0].strip() if wall else '?'}")


if __name__ == "__main__":
    sys.exit(main())
