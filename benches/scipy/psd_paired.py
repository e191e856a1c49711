#!/usr/bin/env python3
"""Issue 21's psd benchmark: `modalkit psd --json` against scipy.signal.welch on a 2^25-sample
float32 WAV (nperseg 4096, Hann, 50 %), in paired, alternating runs.

One command, from the repository root (builds the release binary first):

    cargo build --release && /work/venv/bin/python benches/scipy/psd_paired.py [PAIRS]

PAIRS defaults to 5. Each pair runs modalkit (default precision: auto, which is f32 FFTs for
this float32 input), modalkit with --precision f64, and scipy, one after the other; the order
rotates from pair to pair so that neither side always runs first (or on a warmer cache). The
WAV is generated once into $BENCH_DIR (default /tmp/modalkit-bench; 128 MiB, not committed).

For every run: wall time (perf_counter around fork and wait), CPU time (user + system of the
child, from wait4) and peak RSS (/usr/bin/time -f %M, so the Python parent's pages are not
counted). Printed: every run, `uptime` before and after each pair, the medians, and the ratios
scipy / modalkit of the medians. Targets (issue 21): >= 15x wall, >= 10x CPU, modalkit peak
RSS < 32 MiB.

scipy's side is benches/scipy/psd_vs_scipy.py `welch`: scipy.io.wavfile.read, the samples
converted to float64 (as modalkit's f64 path computes), scipy.signal.welch.
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
HELPER = os.path.join(HERE, "psd_vs_scipy.py")
BIN = os.environ.get("MODALKIT", "target/release/modalkit")
DIR = os.environ.get("BENCH_DIR", "/tmp/modalkit-bench")
WAV = os.path.join(DIR, "s25.wav")
SAMPLES = 1 << 25
ARGS = ["--nperseg", "4096", "--noverlap", "2048", "--window", "hann", "--json"]


def run(cmd, capture=False):
    """(wall_s, cpu_s, max_rss_kib) of one run of cmd, stdout discarded; with `capture`, stdout
    goes to a temporary file and its first 4 KiB come back as a fourth value (a helper's short
    result line; a large document is not kept)."""
    with tempfile.NamedTemporaryFile("r") as rss, tempfile.TemporaryFile("w+") as out:
        t0 = time.perf_counter()
        child = subprocess.Popen(
            ["/usr/bin/time", "-f", "%M", "-o", rss.name, *cmd],
            stdout=out if capture else subprocess.DEVNULL,
        )
        _, status, ru = os.wait4(child.pid, 0)
        wall = time.perf_counter() - t0
        if os.waitstatus_to_exitcode(status) != 0:
            sys.exit(f"failed ({status}): {' '.join(cmd)}")
        kib = int(rss.read().split()[-1])
        if not capture:
            return wall, ru.ru_utime + ru.ru_stime, kib
        out.seek(0)
        return wall, ru.ru_utime + ru.ru_stime, kib, out.read(4096)


def uptime():
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def main():
    pairs = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    if not os.access(BIN, os.X_OK):
        sys.exit(f"no {BIN}: run `cargo build --release` first")
    os.makedirs(DIR, exist_ok=True)
    if not os.path.exists(WAV):
        subprocess.run([sys.executable, HELPER, "gen", WAV, str(SAMPLES), "1"], check=True)
    sides = {
        "modalkit auto": [BIN, "psd", WAV, *ARGS],
        "modalkit f64": [BIN, "psd", WAV, *ARGS, "--precision", "f64"],
        "scipy": [sys.executable, HELPER, "welch", WAV, "4096"],
    }
    names = list(sides)
    res = {n: [] for n in names}
    print(f"{os.cpu_count()} cores; {pairs} pairs; {WAV}")
    for p in range(pairs):
        order = names[p % len(names):] + names[: p % len(names)]
        print(f"pair {p + 1}: {uptime()}")
        for n in order:
            r = run(sides[n])
            res[n].append(r)
            print(f"  {n:14s} wall {r[0]:8.4f} s  cpu {r[1]:8.4f} s  rss {r[2] / 1024:7.1f} MiB")
    print(f"after: {uptime()}")
    med = {n: (statistics.median(r[0] for r in res[n]),
               statistics.median(r[1] for r in res[n]),
               max(r[2] for r in res[n]) / 1024) for n in names}
    print(f"{'median':14s} {'wall_s':>8s} {'cpu_s':>8s} {'peak_rss_MiB':>13s}")
    for n in names:
        w, c, m = med[n]
        print(f"{n:14s} {w:8.4f} {c:8.4f} {m:13.1f}")
    sw, sc, _ = med["scipy"]
    for n in names[:2]:
        w, c, m = med[n]
        print(f"scipy / {n}: wall {sw / w:.1f}x (target 15x), cpu {sc / c:.1f}x (target 10x); "
              f"peak RSS {m:.1f} MiB (target < 32)")


if __name__ == "__main__":
    main()
