#!/usr/bin/env bash
# The command layer's speed against the commit it started from: frf, modes, psd and report
# through the release binary, before (BASE) and after (this working tree).
#
#   benches/command_layer_vs_base.sh [BASE_REV [HEAD_REV]]   # defaults: 56a0804, the work tree
#
# It builds both binaries (release) into $BENCH_DIR (default /tmp/modalkit-cmdbench; a REV is
# exported with `git archive`, the repository is not touched; without HEAD_REV the working
# tree is built as it is), makes one larger hammer record
# with the base binary, then runs every case in 5 pairs, alternating base/head (and which goes
# first), and prints the medians of wall time and of CPU time (user + sys of the process) per
# side, with `uptime` before and after. Outputs go to $BENCH_DIR; the JSON goes to /dev/null.
set -euo pipefail

BASE_REV=${1:-56a0804}
HEAD_REV=${2:-}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
DIR=${BENCH_DIR:-/tmp/modalkit-cmdbench}
PAIRS=${PAIRS:-5}
mkdir -p "$DIR"

# The sources of a revision, exported once.
export_rev() {
    if [ ! -f "$DIR/src-$1/Cargo.toml" ]; then
        mkdir -p "$DIR/src-$1"
        git -C "$ROOT" archive "$1" | tar -x -C "$DIR/src-$1"
    fi
    echo "$DIR/src-$1"
}
BASE_SRC=$(export_rev "$BASE_REV")
HEAD_SRC=$ROOT
if [ -n "$HEAD_REV" ]; then HEAD_SRC=$(export_rev "$HEAD_REV"); fi
echo "building base ($BASE_REV) and head (${HEAD_REV:-work tree}) in release..." >&2
cargo build -q --release --bin modalkit --manifest-path "$BASE_SRC/Cargo.toml" \
    --target-dir "$DIR/target-base"
cargo build -q --release --bin modalkit --manifest-path "$HEAD_SRC/Cargo.toml" \
    --target-dir "$DIR/target-head"
BASE_BIN="$DIR/target-base/release/modalkit"
HEAD_BIN="$DIR/target-head/release/modalkit"

# A longer hammer test: 3 DOF chain, 40 hits at 8192 S/s (about 1.1 M samples x 4 channels).
BIG="$DIR/hammer_40hits.csv"
if [ ! -f "$BIG" ]; then
    "$BASE_BIN" synth hammer --masses 2,1.5,1 --springs 120000,80000,50000 \
        --zeta 0.02,0.015,0.01 --hits 40 --fs 8192 --quiet -o "$BIG"
fi

cd "$ROOT"
OP=tests/data/real/pyuff_operational_4ch/operational_4ch.wav
CASES=(
    "frf_example|frf data/hammer_3dof.csv --input force --output all --json"
    "frf_40hits|frf $BIG --input force --output all --json"
    "frf_random|frf $OP --input 1 --output 2,3,4 --nperseg 4096 --json"
    "modes_40hits|modes $BIG --input force --output all --json"
    "modes_lscf_example|modes data/hammer_3dof.csv --input force --output all --method lscf --json"
    "psd_operational|psd $OP --json"
    "report_example|report data/hammer_3dof.csv -o $DIR/report --force --json"
)

echo "load before: $(uptime)"
python3 - "$BASE_BIN" "$HEAD_BIN" "$PAIRS" "${CASES[@]}" <<'EOF'
import os, resource, statistics, subprocess, sys, time

base, head, pairs = sys.argv[1], sys.argv[2], int(sys.argv[3])
cases = [c.split("|", 1) for c in sys.argv[4:]]

def once(binary, args):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    r = subprocess.run([binary] + args.split() + ["--quiet"], stdout=subprocess.DEVNULL,
                       stderr=subprocess.PIPE)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        sys.exit(f"{binary} {args}: exit {r.returncode}\n{r.stderr.decode()}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu

print(f"{'case':<20} {'base wall':>10} {'head wall':>10} {'ratio':>6} "
      f"{'base cpu':>10} {'head cpu':>10} {'ratio':>6}   ({pairs} pairs, medians, s)")
for name, args in cases:
    runs = {"base": [], "head": []}
    once(head, args)  # warm the page cache
    for i in range(pairs):
        order = [("base", base), ("head", head)]
        if i % 2:
            order.reverse()
        for side, binary in order:
            runs[side].append(once(binary, args))
    bw = statistics.median(w for w, _ in runs["base"])
    hw = statistics.median(w for w, _ in runs["head"])
    bc = statistics.median(c for _, c in runs["base"])
    hc = statistics.median(c for _, c in runs["head"])
    print(f"{name:<20} {bw:>10.3f} {hw:>10.3f} {hw / bw:>6.2f} "
          f"{bc:>10.3f} {hc:>10.3f} {hc / bc:>6.2f}")
EOF
echo "load after: $(uptime)"
