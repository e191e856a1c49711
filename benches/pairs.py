"""Paired, alternating timing of two programs on a shared machine (imported by the
*_vs_*.py benchmark scripts; not run on its own).

Each side is a command. A side that prints a line `RESULT wall_ms=<x> cpu_ms=<y>` reports
its own per-call figures (the median wall time of its timed calls, and the process CPU time of
those calls divided by their number); for a side that prints none, the whole process counts
(wall and user+sys CPU as /usr/bin/time -v measures them). Every run is wrapped in
/usr/bin/time -v for the peak RSS. The sides alternate (A B, B A, A B, ..) so that a change in
the machine's load hits both alike; the medians over the pairs are compared.
"""
import re
import statistics
import subprocess


def uptime():
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def run_once(cmd):
    r = subprocess.run(["/usr/bin/time", "-v", *cmd], capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stderr[-2000:]}")

    def field(name):
        for line in r.stderr.splitlines():
            if name in line:
                return line.split(": ", 1)[1].strip()
        raise SystemExit(f"/usr/bin/time gave no '{name}'")

    rss_mb = int(field("Maximum resident set size")) / 1024
    m = re.search(r"RESULT wall_ms=([0-9.eE+-]+) cpu_ms=([0-9.eE+-]+)", r.stdout)
    if m:
        wall, cpu = float(m.group(1)), float(m.group(2))
    else:
        parts = [float(x) for x in field("Elapsed (wall clock)").split(":")]
        wall = 0.0
        for p in parts:
            wall = wall * 60 + p
        wall *= 1e3
        cpu = (float(field("User time")) + float(field("System time"))) * 1e3
    return {"wall_ms": wall, "cpu_ms": cpu, "rss_mb": rss_mb}


def compare(name_a, cmd_a, name_b, cmd_b, pairs=5):
    """Runs `pairs` alternating pairs; prints every run, the medians and the ratio b / a."""
    print("uptime before:", uptime())
    runs = {name_a: [], name_b: []}
    for p in range(pairs):
        order = [(name_a, cmd_a), (name_b, cmd_b)]
        if p % 2:
            order.reverse()
        for name, cmd in order:
            r = run_once(cmd)
            runs[name].append(r)
            print(f"  pair {p + 1}: {name:>10}: wall {r['wall_ms']:9.2f} ms  cpu {r['cpu_ms']:9.2f} ms"
                  f"  peak RSS {r['rss_mb']:7.1f} MB", flush=True)
    print("uptime after: ", uptime())
    med = {n: {k: statistics.median(r[k] for r in rs) for k in ("wall_ms", "cpu_ms", "rss_mb")}
           for n, rs in runs.items()}
    for n in (name_a, name_b):
        m = med[n]
        print(f"median {n:>10}: wall {m['wall_ms']:9.2f} ms  cpu {m['cpu_ms']:9.2f} ms"
              f"  peak RSS {m['rss_mb']:7.1f} MB")
    ratio_wall = med[name_b]["wall_ms"] / med[name_a]["wall_ms"]
    ratio_cpu = med[name_b]["cpu_ms"] / med[name_a]["cpu_ms"]
    per_pair = [b["wall_ms"] / a["wall_ms"] for a, b in zip(runs[name_a], runs[name_b])]
    print(f"ratio {name_b} / {name_a}: wall {ratio_wall:.1f}x, cpu {ratio_cpu:.1f}x "
          f"(per pair, wall: {', '.join(f'{x:.1f}' for x in per_pair)})")
    return med
