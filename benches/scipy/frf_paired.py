#!/usr/bin/env python3
"""Issue 21's frf benchmark: `modalkit frf` against the scipy.signal job of frf_vs_scipy.py on
its 20-hit record (1 force + 8 responses, 65536-sample frames, 51.2 kHz float32 WAV), in
paired, alternating runs.

One command, from the repository root (builds the release binary first):

    cargo build --release && /work/venv/bin/python benches/scipy/frf_paired.py [PAIRS]

PAIRS defaults to 5. Each pair runs, in an order that rotates from pair to pair:
  - modalkit text: the job as frf_vs_scipy.py prints it (read, hits, checks, H1/H2/coherence
    of 8 outputs, sampling checks, text summary), default precision;
  - modalkit f64: the same with `--precision f64`;
  - modalkit json: the same with `--json` (input hashed, 8 x 32769 lines of JSON written);
  - scipy: `frf_vs_scipy.py --run scipy` (scipy.io.wavfile.read, hit detection with numpy,
    scipy.signal.welch/csd per hit and output, boxcar window of the frame length).
The WAV is generated once into $BENCH_DIR (default /tmp/modalkit-bench; 47 MB, not committed).

For every run: wall time (perf_counter around fork and wait), CPU time (user + system of the
child, from wait4) and peak RSS (/usr/bin/time -f %M). The scipy child includes the Python
start-up and the imports, as a user running a script pays them; its own timing of the job
alone (job_wall_s, job_cpu_s) is printed as well, and a second pair of ratios against it.
Printed: every run, `uptime` before each pair and after, the medians and the ratios
scipy / modalkit of the medians. Targets (issue 21): >= 15x wall, >= 10x CPU.
"""
import os
import re
import statistics
import subprocess
import sys

from psd_paired import run, uptime  # the same directory; its main() runs only as a script

HERE = os.path.dirname(os.path.abspath(__file__))
HELPER = os.path.join(HERE, "frf_vs_scipy.py")
BIN = os.environ.get("MODALKIT", "target/release/modalkit")
DIR = os.environ.get("BENCH_DIR", "/tmp/modalkit-bench")
WAV = os.path.join(DIR, "frf20.wav")
FS = 51200
FRAME = 65536
PRE = 655
ARGS = ["--input", "1", "--output", "2,3,4,5,6,7,8,9", "--frame", str(FRAME / FS),
        "--pretrigger", str(PRE / FS)]


def main():
    pairs = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    if not os.access(BIN, os.X_OK):
        sys.exit(f"no {BIN}: run `cargo build --release` first")
    os.makedirs(DIR, exist_ok=True)
    if not os.path.exists(WAV):
        subprocess.run([sys.executable, HELPER, "--wav", WAV, "--repeat", "1"], check=True,
                       stdout=subprocess.DEVNULL)
    sides = {
        "modalkit text": [BIN, "frf", WAV, *ARGS],
        "modalkit f64": [BIN, "frf", WAV, *ARGS, "--precision", "f64"],
        "modalkit json": [BIN, "frf", WAV, *ARGS, "--json"],
        "scipy": [sys.executable, HELPER, "--run", "scipy", "--wav", WAV],
    }
    if os.environ.get("NO_PRECISION"):
        # A binary from before the --precision flag (the "before" figures).
        del sides["modalkit f64"]
    names = list(sides)
    res = {n: [] for n in names}
    job = []
    print(f"{os.cpu_count()} cores; {pairs} pairs; {BIN}; {WAV}")
    for p in range(pairs):
        order = names[p % len(names):] + names[: p % len(names)]
        print(f"pair {p + 1}: {uptime()}")
        for n in order:
            w, c, kib, text = run(sides[n], capture=True)
            res[n].append((w, c, kib))
            extra = ""
            if n == "scipy":
                m = re.search(r"job_wall_s=(\S+) job_cpu_s=(\S+) hits=(\d+)", text)
                job.append((float(m.group(1)), float(m.group(2))))
                extra = f"  (job alone: wall {job[-1][0]:.4f} s, cpu {job[-1][1]:.4f} s, " \
                        f"{m.group(3)} hits)"
            print(f"  {n:14s} wall {w:8.4f} s  cpu {c:8.4f} s  rss {kib / 1024:7.1f} MiB{extra}")
    print(f"after: {uptime()}")
    med = {n: (statistics.median(r[0] for r in res[n]),
               statistics.median(r[1] for r in res[n]),
               max(r[2] for r in res[n]) / 1024) for n in names}
    print(f"{'median':14s} {'wall_s':>8s} {'cpu_s':>8s} {'peak_rss_MiB':>13s}")
    for n in names:
        w, c, m = med[n]
        print(f"{n:14s} {w:8.4f} {c:8.4f} {m:13.1f}")
    jw = statistics.median(j[0] for j in job)
    jc = statistics.median(j[1] for j in job)
    print(f"{'scipy job':14s} {jw:8.4f} {jc:8.4f}  (inside the process: no start-up, no imports)")
    sw, sc, _ = med["scipy"]
    for n in names[:-1]:
        w, c, _ = med[n]
        print(f"scipy / {n}: wall {sw / w:.1f}x, cpu {sc / c:.1f}x (targets 15x, 10x); "
              f"scipy job alone / {n}: wall {jw / w:.1f}x, cpu {jc / c:.1f}x")


if __name__ == "__main__":
    main()
