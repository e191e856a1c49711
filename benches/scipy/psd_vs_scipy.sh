#!/usr/bin/env bash
# Times `modalkit psd` against scipy.signal.welch on the same float32 WAV, end to end (process
# start to exit, reading included), and records peak memory (max RSS of the process).
#
#   benches/scipy/psd_vs_scipy.sh [REPEATS]      (default 5; run from the repository root)
#
# Needs a release build (cargo build --release) and Python with the pinned numpy 2.3.5 / scipy 1.17.1 ($PYTHON, default python3).
# The WAVs are generated into $BENCH_DIR (default /tmp/modalkit-bench) and not committed:
# 2^22 and 2^25 samples single channel (8x apart, for memory), and 2^23 samples x 4 channels
# (the CSD matrix). nperseg 4096, Hann, 50% overlap throughout.
set -euo pipefail
REPEATS=${1:-5}
PY=${PYTHON:-python3}
BIN=${MODALKIT:-target/release/modalkit}
DIR=${BENCH_DIR:-/tmp/modalkit-bench}
HELPER="$(dirname "$0")/psd_vs_scipy.py"
mkdir -p "$DIR"

[ -x "$BIN" ] || { echo "build first: cargo build --release" >&2; exit 2; }
for spec in "s22:4194304:1" "s25:33554432:1" "c4:8388608:4" "c1:8388608:1"; do
  IFS=: read -r name n ch <<<"$spec"
  [ -f "$DIR/$name.wav" ] || "$PY" "$HELPER" gen "$DIR/$name.wav" "$n" "$ch"
done

# One timed run: prints "wall_s cpu_s max_rss_kib" (cpu = user + system time of the process;
# wall from perf_counter around fork and wait, peak RSS from wait4's rusage, as
# /usr/bin/time -v reports them but with sub-millisecond wall and CPU resolution).
timed() { "$PY" "$HELPER" time "$@"; }

# min and median of a list of numbers on stdin.
minmed() { sort -g | awk '{a[NR]=$1} END {m=(NR%2)?a[(NR+1)/2]:(a[NR/2]+a[NR/2+1])/2; printf "%.4f %.4f", a[1], m}'; }

# REPEATS runs: prints "wall_min wall_median cpu_min cpu_median max_rss_mib".
series() {
  local walls=() cpus=() rss=0
  for _ in $(seq "$REPEATS"); do
    read -r w c r < <(timed "$@") || exit 1
    walls+=("$w"); cpus+=("$c"); [ "$r" -gt "$rss" ] && rss=$r
  done
  echo "$(printf '%s\n' "${walls[@]}" | minmed) $(printf '%s\n' "${cpus[@]}" | minmed) $(awk -v r="$rss" 'BEGIN {printf "%.1f", r/1024}')"
}

echo "machine: $(nproc) cores; repeats: $REPEATS; $(date -u +%FT%TZ); load average $(cut -d' ' -f1-3 /proc/loadavg)"
FMT='%-32s %8s %8s %8s %8s %8s\n'
printf "$FMT" "job" "wall_min" "wall_med" "cpu_min" "cpu_med" "rss_MiB"
declare -A RES
for job in s22 s25; do
  RES[mk_$job]=$(series "$BIN" psd "$DIR/$job.wav" --nperseg 4096 --noverlap 2048 --window hann --json)
  printf "$FMT" "modalkit psd $job" ${RES[mk_$job]}
done
# The same job without --json: no sha256 of the input (scipy's script does not hash either).
RES[mk_s25_table]=$(series "$BIN" psd "$DIR/s25.wav" --nperseg 4096 --noverlap 2048 --window hann)
printf "$FMT" "modalkit psd s25 (table, no sha)" ${RES[mk_s25_table]}
RES[sp_s25]=$(series "$PY" "$HELPER" welch "$DIR/s25.wav" 4096)
printf "$FMT" "scipy welch s25" ${RES[sp_s25]}
"$PY" "$HELPER" welch "$DIR/s25.wav" 4096 | sed 's/^/  scipy in-process: /'
RES[mk_c1]=$(series "$BIN" psd "$DIR/c1.wav" --nperseg 4096 --json)
printf "$FMT" "modalkit psd 1ch 2^23" ${RES[mk_c1]}
RES[mk_c4]=$(series "$BIN" psd "$DIR/c4.wav" --nperseg 4096 --cross --json)
printf "$FMT" "modalkit psd --cross 4ch 2^23" ${RES[mk_c4]}
RES[sp_c4]=$(series "$PY" "$HELPER" csd "$DIR/c4.wav" 4096)
printf "$FMT" "scipy csd matrix 4ch 2^23" ${RES[sp_c4]}

ratio() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.1f", a / b}'; }
read -r mk_wmin mk_wmed mk_cmin mk_cmed _ <<<"${RES[mk_s25]}"
read -r sp_wmin sp_wmed sp_cmin sp_cmed _ <<<"${RES[sp_s25]}"
echo "speed-up on 2^25 samples (scipy / modalkit): wall min $(ratio "$sp_wmin" "$mk_wmin")x, wall median $(ratio "$sp_wmed" "$mk_wmed")x; cpu min $(ratio "$sp_cmin" "$mk_cmin")x, cpu median $(ratio "$sp_cmed" "$mk_cmed")x"
read -r mt_wmin mt_wmed mt_cmin mt_cmed _ <<<"${RES[mk_s25_table]}"
echo "  without --json (no input sha256): wall median $(ratio "$sp_wmed" "$mt_wmed")x, cpu median $(ratio "$sp_cmed" "$mt_cmed")x"
read -r _ _ _ _ rss22 <<<"${RES[mk_s22]}"; read -r _ _ _ _ rss25 <<<"${RES[mk_s25]}"
echo "modalkit peak memory: $rss22 MiB at 2^22 samples, $rss25 MiB at 2^25 samples"
read -r c1_wmin c1_wmed c1_cmin c1_cmed _ <<<"${RES[mk_c1]}"; read -r c4_wmin c4_wmed c4_cmin c4_cmed _ <<<"${RES[mk_c4]}"
echo "4-channel full CSD matrix (4 auto + 6 cross) / single-channel PSD, same length: wall median $(ratio "$c4_wmed" "$c1_wmed")x, cpu median $(ratio "$c4_cmed" "$c1_cmed")x; per pair (6): $(awk -v a="$c4_cmed" -v b="$c1_cmed" 'BEGIN{printf "%.2f", a/b/6}')x of one PSD (cpu)"
