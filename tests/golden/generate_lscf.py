#!/usr/bin/env python3
"""Golden reference for modalkit's LSCF and LSFD, from sdypy-EMA (pinned).

Run with the pinned environment (CI never runs this; its output is committed):

    /work/venv/bin/python tests/golden/generate_lscf.py

Four FRF sets (accelerance of every DOF of a 3-DOF system with unit mass matrix, natural
frequencies and modal damping as given, shapes from a fixed orthogonal matrix, force at DOF 0):
three separated modes, a pair 0.5 % apart with 1 % damping, an 8 % damped mode between two
lightly damped ones, and the first set with 0.5 % complex Gaussian noise (relative to |H| per
line). For each: sdypy-EMA's LSCF poles (Model.get_poles, method "lscf") at polynomial orders
ORDERS, and sdypy-EMA's LSFD residues (EMA.LSFD, lower and upper residuals) for the poles of the
highest order nearest to the true modes. sdypy's grid starts at 0 Hz; lines below `lower` are
zero (they do not enter its normal equations) and only the band lines are stored. sdypy cuts the
data at the line nearest `upper` (exclusive), so the band's top line is upper - df.
Inputs are stored in the JSON, rounded to 10 significant digits (the stored values are the
inputs of both sides).
"""
import json
import pathlib

import numpy as np
import scipy
import sdypy.EMA as sdypy_ema
from importlib.metadata import version
from sdypy import EMA

assert np.__version__ == "2.3.5", np.__version__
assert scipy.__version__ == "1.17.1", scipy.__version__
assert version("sdypy-EMA") == "0.31.0", version("sdypy-EMA")

HERE = pathlib.Path(__file__).resolve().parent
SEED = 20261218
POL_ORDER_HIGH = 20            # sdypy orders 2, 4, .., 40
ORDERS = [6, 10, 20, 30, 40]


def system_frfs(freqs, zetas, f):
    n = len(freqs)
    a = np.array([[1.0 + ((i * 7 + j * 3) % 5) * 0.3 + (1.0 if i == j else 0.0)
                   for j in range(n)] for i in range(n)])
    q, _ = np.linalg.qr(a)
    wn = 2 * np.pi * np.asarray(freqs)
    w = 2 * np.pi * f
    # Modal superposition (proportional damping, unit modal masses): accelerance at every DOF
    # for a force at DOF 0.
    h = np.zeros((n, len(f)), dtype=complex)
    for r in range(n):
        den = wn[r] ** 2 - w ** 2 + 2j * zetas[r] * wn[r] * w
        h += np.outer(q[:, r] * q[0, r], -w ** 2 / den)
    return h, q


CASES = [
    ("separated", [40.0, 95.0, 160.0], [0.02, 0.015, 0.01], 0.5, 10.0, 240.0, 0.0),
    ("close_pair", [100.0, 100.5, 130.0], [0.01, 0.01, 0.01], 0.1, 80.0, 150.0, 0.0),
    ("damped_between", [80.0, 100.0, 120.0], [0.01, 0.08, 0.01], 0.25, 50.0, 160.0, 0.0),
    ("separated_noisy", [40.0, 95.0, 160.0], [0.02, 0.015, 0.01], 0.5, 10.0, 240.0, 0.005),
]

rng = np.random.default_rng(SEED)
out = {"sdypy_ema": version("sdypy-EMA"), "orders": ORDERS, "cases": []}
for name, freqs, zetas, df, lower, upper, noise in CASES:
    f = np.arange(0, round(upper / df) + 1) * df
    h, q = system_frfs(freqs, zetas, f)
    if noise > 0:
        h = h + noise * np.abs(h) * (rng.standard_normal(h.shape) + 1j * rng.standard_normal(h.shape))
    lo = int(round(lower / df))
    h[:, :lo] = 0.0
    h = np.array([[complex(float(f"{v.real:.10g}"), float(f"{v.imag:.10g}")) for v in row] for row in h])
    model = EMA.Model(frf=h, freq=f, lower=lower, upper=upper, pol_order_high=POL_ORDER_HIGH,
                      frf_form="accelerance")
    model.get_poles(method="lscf", show_progress=False)
    top = len(model.freq) - 1
    poles = {}
    for j, p in zip(range(2, 2 * POL_ORDER_HIGH + 1, 2), model.all_poles):
        if j in ORDERS:
            poles[str(j)] = {"re": p.real.tolist(), "im": p.imag.tolist()}
    last = model.all_poles[-1]
    chosen = []
    for fr in freqs:
        cand = [p for p in last if p.imag > 0]
        chosen.append(min(cand, key=lambda p: abs(abs(p) / (2 * np.pi) - fr)))
    chosen = np.array(chosen)
    hband = model.frf
    A, _, LR, UR = sdypy_ema.EMA.LSFD(chosen, hband, model.freq, True, True, lo, top + 1,
                                     frf_form="accelerance")
    out["cases"].append({
        "name": name,
        "truth": {"frequency_hz": freqs, "zeta": zetas, "shapes": q.T.tolist()},
        "noise": noise,
        "df_hz": df,
        "band_hz": [f[lo], model.freq[top]],
        "frequency_hz": f[lo:top + 1].tolist(),
        "frf_re": [row[lo:top + 1].real.tolist() for row in h],
        "frf_im": [row[lo:top + 1].imag.tolist() for row in h],
        "sampling_time_s": model.sampling_time,
        "poles": poles,
        "lsfd": {
            "poles_re": chosen.real.tolist(), "poles_im": chosen.imag.tolist(),
            "residue_re": A.real.tolist(), "residue_im": A.imag.tolist(),
        },
    })

path = HERE / "lscf_sdypy.json"
path.write_text(json.dumps(out, separators=(",", ":")))
print(f"wrote {path} ({path.stat().st_size} bytes)")
