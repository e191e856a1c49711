#!/bin/sh
# Peak resident memory and time of `modalkit report` on the real operational record
# (4 x 222 400 float32 samples, 69.5 s) and on the same record repeated 8 and 16 times: the
# streamed report's peak must not grow with the length (see docs/report.md).
#
#   PYTHON=/path/to/python-with-numpy-and-scipy sh benches/report_memory.sh
set -eu
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
cargo build --release --quiet
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
wav=tests/data/real/pyuff_operational_4ch/operational_4ch.wav
"$PYTHON" - "$wav" "$tmp" <<'PY'
import sys
import numpy as np
from scipy.io import wavfile
fs, x = wavfile.read(sys.argv[1])
for k in (1, 8, 16):
    wavfile.write(f"{sys.argv[2]}/x{k}.wav", fs, np.tile(x, (k, 1)))
PY
for k in 1 8 16; do
    /usr/bin/time -f "${k}x: %e s wall, %U s user, %M KB peak RSS" \
        target/release/modalkit report "$tmp/x$k.wav" -o "$tmp/report$k" --quiet >/dev/null
done
