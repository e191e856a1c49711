"""Benchmark (not a test): the Dask fleet example (examples/python/fleet_dask.py) on a
LocalCluster of 1 worker against 2 workers, in paired, alternating runs.

One command (from the repository root, in a venv with modalkit, dask[distributed], pyarrow):

    python python/bench/fleet_workers.py

Options: --files 200 (recordings synthesized once, in a temporary folder), --pairs 5.

Each run starts a LocalCluster (processes, one thread each), imports modalkit on every worker,
then times the example's own per-file task (`analyse`: read, check, psd band levels, damping
of every mode) over all files: client.map + gather. Cluster start-up is not in the time.
Printed per worker count: median wall time, the workers' CPU time (summed over workers,
from time.process_time on each), every run's wall time, and the median per-round speed-up;
the drift recovered on the last run of each; `uptime` before and after.
"""

import argparse
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples" / "python"))

import fleet_dask  # noqa: E402  (the example itself: its task and its fleet)


def uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        import os

        return f"load average {os.getloadavg()}"


def cpu_seconds() -> float:
    return time.process_time()


def warm() -> bool:
    import modalkit  # noqa: F401

    return True


def one_run(paths, workers):
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        client.run(warm)
        cpu0 = sum(client.run(cpu_seconds).values())
        t0 = time.perf_counter()
        futures = client.map(fleet_dask.analyse, [str(p) for p in paths], pure=False)
        rows = sorted(client.gather(futures), key=lambda r: r["hour"])
        wall = time.perf_counter() - t0
        cpu = sum(client.run(cpu_seconds).values()) - cpu0
    return wall, cpu, rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--files", type=int, default=200)
    ap.add_argument("--pairs", type=int, default=5)
    args = ap.parse_args()
    print(f"uptime before: {uptime()}", flush=True)
    with tempfile.TemporaryDirectory(prefix="modalkit-fleet-") as tmp:
        paths = fleet_dask.synthesize(pathlib.Path(tmp) / "recordings", args.files)
        wall = {1: [], 2: []}
        cpu = {1: [], 2: []}
        drift = {}
        for r in range(args.pairs):
            for workers in (1, 2) if r % 2 == 0 else (2, 1):
                w, c, rows = one_run(paths, workers)
                wall[workers].append(w)
                cpu[workers].append(c)
                drift[workers] = fleet_dask.drift_summary(rows, args.files)
                print(f"  round {r + 1}, {workers} worker(s): {w:.2f} s wall, {c:.2f} s CPU",
                      flush=True)
    print(f"{args.files} files, the example's analyse() per file:")
    for workers in (1, 2):
        runs = ", ".join(f"{w:.2f}" for w in wall[workers])
        print(f"  {workers} worker(s): wall median {statistics.median(wall[workers]):.2f} s, "
              f"workers' CPU median {statistics.median(cpu[workers]):.2f} s   (wall runs: {runs})")
    ratios = [a / b for a, b in zip(wall[1], wall[2])]
    print(f"  speed-up 1 -> 2 workers: median per-round wall ratio {statistics.median(ratios):.2f}x")
    for workers in (1, 2):
        text = "; ".join(
            f"{k}: recovered {d['recovered_drift_percent']:+.4f} % (truth "
            f"{d['true_drift_percent']:+.4f} %), trend within {d['trend_max_error_percent']:.4f} %"
            f" of the truth, {d['files_with_mode']} files"
            for k, d in drift[workers].items()
        )
        print(f"  drift, last run on {workers} worker(s): {text}")
    print(f"uptime after: {uptime()}")


if __name__ == "__main__":
    main()
