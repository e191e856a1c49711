#!/usr/bin/env python3
"""pyuff against modalkit reading the same ASCII UFF 58 file (4 x 2^18 single-precision
samples, E13.5, 13.8 MB, written by modalkit into /tmp). One command, from the repository root:

    /work/venv/bin/python benches/uff_vs_pyuff.py

It builds the timing example (`cargo build --release --example uff_read_time`; `--no-build`
skips that and uses the binary in target/release/examples), writes the file,
then runs 5 pairs, alternating which side goes first. Each side runs in its own process: one
untimed read (page cache, allocator), then one timed read of the whole file into memory
values (pyuff: `UFF(path).read_sets()`; modalkit: read, parse, Recording). It prints every
pair, the medians of wall and CPU time per side, their ratios, and `uptime` before and after:
quote the ratios with that load. The issue's target is a ratio of at least 20.
"""
import json
import pathlib
import statistics
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
EXE = ROOT / "target" / "release" / "examples" / "uff_read_time"
PATH = "/tmp/uff_bench_ascii.uff"
N = 1 << 18
PAIRS = 5

PYUFF = r"""
import json, sys, time
import pyuff
assert pyuff.__version__ == "2.5.8", pyuff.__version__
path = sys.argv[1]
pyuff.UFF(path).read_sets()
t, c = time.perf_counter(), time.process_time()
sets = pyuff.UFF(path).read_sets()
c, t = time.process_time() - c, time.perf_counter() - t
samples = sum(len(s["data"]) for s in sets if s["type"] == 58)
print(json.dumps({"seconds": t, "cpu_seconds": c, "samples": samples}))
"""


def run(cmd):
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def pyuff_once():
    return run([sys.executable, "-c", PYUFF, PATH])


def modalkit_once():
    return run([str(EXE), PATH])


def main():
    if "--no-build" not in sys.argv:
        subprocess.run(["cargo", "build", "--release", "--example", "uff_read_time"],
                       cwd=ROOT, check=True)
    subprocess.run([str(EXE), "--write", PATH, str(N)], check=True)
    size = pathlib.Path(PATH).stat().st_size
    print(f"file {PATH}: {size / 1e6:.1f} MB, {4 * N} values")
    print("uptime before:", subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip())
    py, mk = [], []
    for k in range(PAIRS):
        order = [("pyuff", pyuff_once), ("modalkit", modalkit_once)]
        if k % 2:
            order.reverse()
        got = {}
        for name, f in order:
            got[name] = f()
            assert got[name]["samples"] == 4 * N, got[name]
        py.append(got["pyuff"])
        mk.append(got["modalkit"])
        print(f"pair {k + 1} ({order[0][0]} first): pyuff {got['pyuff']['seconds']:.4f} s wall "
              f"{got['pyuff']['cpu_seconds']:.4f} s CPU; modalkit {got['modalkit']['seconds']:.4f} s "
              f"wall {got['modalkit']['cpu_seconds']:.4f} s CPU")
    print("uptime after: ", subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip())
    for key, label in [("seconds", "wall"), ("cpu_seconds", "CPU ")]:
        p = statistics.median(r[key] for r in py)
        m = statistics.median(r[key] for r in mk)
        print(f"median {label}: pyuff {p:.4f} s ({size / p / 1e6:.1f} MB/s), modalkit {m:.4f} s "
              f"({size / m / 1e6:.1f} MB/s), ratio {p / m:.1f}x")


if __name__ == "__main__":
    main()
