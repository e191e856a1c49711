"""Golden outputs for modalkit's zero-phase Butterworth filters and Hilbert transform.

Run with the project's venv (numpy 2.3.5, scipy 1.17.1):
    /work/venv/bin/python tests/golden/generate_damping.py
Writes tests/golden/damping_filters.json. Fixed seed; inputs are stored in the file so the
Rust test does not depend on numpy's random generator.
"""
import json
import pathlib

import numpy as np
import scipy
import scipy.signal as sig

FS = 1000.0
N = 1000
rng = np.random.default_rng(20261213)
t = np.arange(N) / FS
x = (
    2.0
    + 0.3 * t
    + np.exp(-3.0 * t) * np.sin(2 * np.pi * 80.0 * t + 0.3)
    + 0.5 * np.sin(2 * np.pi * 13.0 * t)
    + 0.2 * rng.standard_normal(N)
)

cases = []
for order, btype, wn in [
    (4, "bandpass", [40.0, 120.0]),
    (3, "bandpass", [5.0, 300.0]),
    (2, "bandpass", [70.0, 90.0]),
    (5, "lowpass", 100.0),
    (2, "highpass", 10.0),
    (1, "highpass", 30.0),
]:
    sos = sig.butter(order, wn, btype=btype, fs=FS, output="sos")
    cases.append(
        {
            "order": order,
            "btype": btype,
            "wn_hz": wn,
            "sosfilt": sig.sosfilt(sos, x).tolist(),
            "sosfiltfilt": sig.sosfiltfilt(sos, x).tolist(),
        }
    )

hilbert = []
for n in (N, N - 1):
    z = sig.hilbert(x[:n])
    hilbert.append({"n": n, "re": z.real.tolist(), "im": z.imag.tolist()})

out = {
    "generator": "tests/golden/generate_damping.py",
    "numpy": np.__version__,
    "scipy": scipy.__version__,
    "fs_hz": FS,
    "x": x.tolist(),
    "filters": cases,
    "hilbert": hilbert,
}
path = pathlib.Path(__file__).with_name("damping_filters.json")
path.write_text(json.dumps(out))
print(f"wrote {path}")
