#!/usr/bin/env python3
"""Golden reference outputs for modalkit's FRF tests (random excitation), from scipy.signal.

Run with the pinned environment (CI never runs this; its output is committed):

    /work/venv/bin/python tests/golden/generate_frf.py

Writes tests/golden/frf_random.json: a white force f and two responses (x1: f delayed by
DELAY samples plus noise; x2: f through a 2nd-order low-pass plus noise), and for each
response H1 = csd(f, x) / welch(f), H2 = welch(x) / conj(csd(f, x)) and
coherence(f, x), all with the same Welch settings. scipy's csd conjugates its first argument,
so H1 of a pure delay d has phase -2 pi f d / fs.
Inputs are stored in the JSON; float formatting is Python's repr (round-trips float64).
"""
import json
import pathlib

import numpy as np
import scipy
import scipy.signal as sig

assert np.__version__ == "2.3.5", np.__version__
assert scipy.__version__ == "1.17.1", scipy.__version__

HERE = pathlib.Path(__file__).resolve().parent
SEED = 20261213 + 6

FS = 1000.0
N = 4096
DELAY = 3
SETTINGS = dict(fs=FS, window="hann", nperseg=256, noverlap=128, detrend="constant",
                scaling="density")

rng = np.random.default_rng(SEED)
f = rng.standard_normal(N)
x1 = np.concatenate([np.zeros(DELAY), f[:-DELAY]]) + 0.05 * rng.standard_normal(N)
b, a = sig.butter(2, 120.0, fs=FS)
x2 = sig.lfilter(b, a, f) + 0.1 * rng.standard_normal(N)

outputs = []
for name, x in [("x1", x1), ("x2", x2)]:
    freq, pff = sig.welch(f, **SETTINGS)
    _, pxx = sig.welch(x, **SETTINGS)
    _, pfx = sig.csd(f, x, **SETTINGS)
    _, coh = sig.coherence(f, x, **{k: v for k, v in SETTINGS.items() if k != "scaling"})
    h1 = pfx / pff
    h2 = pxx / np.conj(pfx)
    outputs.append({
        "name": name,
        "h1_re": h1.real.tolist(),
        "h1_im": h1.imag.tolist(),
        "h2_re": h2.real.tolist(),
        "h2_im": h2.imag.tolist(),
        "coherence": coh.tolist(),
    })

doc = {
    "generator": "tests/golden/generate_frf.py",
    "numpy": np.__version__,
    "scipy": scipy.__version__,
    "seed": SEED,
    "sample_rate_hz": FS,
    "delay_samples": DELAY,
    "settings": {k: v for k, v in SETTINGS.items() if k != "fs"},
    "force": f.tolist(),
    "x1": x1.tolist(),
    "x2": x2.tolist(),
    "frequency_hz": freq.tolist(),
    "outputs": outputs,
}
(HERE / "frf_random.json").write_text(json.dumps(doc))
print("wrote", HERE / "frf_random.json")
