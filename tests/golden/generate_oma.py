#!/usr/bin/env python3
"""Golden reference for modalkit's operational modal analysis, from pyOMA2 (FDD and SSI-cov).

Run with the pinned environment (CI never runs this; its outputs are committed):

    /work/venv/bin/python tests/golden/generate_oma.py

1. Synthesizes an ambient record of a 5-mass chain fixed at one end (k/m = 304600 s^-2,
   modal damping 1.5 %, modes near 25, 73, 115, 148 and 169 Hz): independent white forces
   at every mass, computed in the frequency domain (X = H F, the exact periodic steady
   state), accelerations at every mass plus 1 % sensor noise; 40 s at 500 Hz, fixed seed.
   The record is written as float32 WAV to tests/data/synth/ambient_5dof_500hz.wav (the
   input of the Rust test) and the samples pyOMA2 saw are exactly those float32 values.
2. Runs pyOMA2 FDD (nxseg 2048, Hann, 50 % overlap) and SSI-cov (40 block rows, orders
   2..80 step 2) on it and on the real 4-channel operational record
   (tests/data/real/pyuff_operational_4ch/operational_4ch.wav; FDD nxseg 4096).
   pyOMA2 does not pick modes by itself: the frequencies handed to its `mpe` are the true
   ones for the synthesized record, and for the real record the frequencies where pyOMA2's
   own stable SSI poles recur in at least 40 % of the orders (computed below), for both
   records (its SSI `mpe` matches them within 0.05 Hz, so the true frequencies are not
   handed to it); the true frequencies are stored alongside.

Writes tests/golden/oma_pyoma2.json.
"""
import json
import pathlib
import wave

import numpy as np
import scipy
import pyoma2
from importlib.metadata import version
from pyoma2.algorithms import FDD, SSI
from pyoma2.setup import SingleSetup

assert np.__version__ == "2.3.5", np.__version__
assert scipy.__version__ == "1.17.1", scipy.__version__
assert version("pyoma-2") == "1.4.3", version("pyoma-2")

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent
SEED = 20261218
FS = 500.0
DURATION_S = 40.0
K_OVER_M = 304_600.0
ZETA = 0.015
NOISE = 0.01
BLOCK_ROWS = 40
ORDERS = (2, 80)
ORDER_STEP = 2


def chain_modes(n=5):
    k = np.zeros((n, n))
    for i in range(n):
        k[i, i] = 2.0 * K_OVER_M if i < n - 1 else K_OVER_M
        if i > 0:
            k[i, i - 1] = k[i - 1, i] = -K_OVER_M
    lam, phi = np.linalg.eigh(k)  # unit masses: phi is mass-normalized
    return np.sqrt(lam), phi


def synthesize():
    rng = np.random.default_rng(SEED)
    n = int(FS * DURATION_S)
    wn, phi = chain_modes()
    freqs = np.fft.rfftfreq(n, 1.0 / FS)
    w = 2 * np.pi * freqs
    nlines = len(freqs)
    forces = rng.standard_normal((5, nlines)) + 1j * rng.standard_normal((5, nlines))
    forces[:, 0] = 0.0
    forces[:, -1] = 0.0
    modal = phi.T @ forces  # modal forces, one row per mode
    den = wn[:, None] ** 2 - w[None, :] ** 2 + 2j * ZETA * wn[:, None] * w[None, :]
    disp = phi @ (modal / den)
    acc = -(w[None, :] ** 2) * disp
    x = np.fft.irfft(acc, n=n, axis=1)
    x /= np.sqrt(np.mean(x**2))  # unit overall rms; only ratios matter
    for c in range(5):
        rms = np.sqrt(np.mean(x[c] ** 2))
        x[c] += NOISE * rms * rng.standard_normal(n)
    return x.astype(np.float32), wn / (2 * np.pi), phi


def write_wav(path, x, fs):
    """float32 WAV (format 3), channels interleaved."""
    path.parent.mkdir(parents=True, exist_ok=True)
    data = np.ascontiguousarray(x.T).astype("<f4").tobytes()
    nch = x.shape[0]
    with open(path, "wb") as f:
        f.write(b"RIFF")
        f.write((4 + 26 + 12 + 8 + len(data)).to_bytes(4, "little"))
        f.write(b"WAVE")
        f.write(b"fmt ")
        f.write((18).to_bytes(4, "little"))
        f.write((3).to_bytes(2, "little"))
        f.write(nch.to_bytes(2, "little"))
        f.write(int(fs).to_bytes(4, "little"))
        f.write((int(fs) * 4 * nch).to_bytes(4, "little"))
        f.write((4 * nch).to_bytes(2, "little"))
        f.write((32).to_bytes(2, "little"))
        f.write((0).to_bytes(2, "little"))
        f.write(b"fact")
        f.write((4).to_bytes(4, "little"))
        f.write(x.shape[1].to_bytes(4, "little"))
        f.write(b"data")
        f.write(len(data).to_bytes(4, "little"))
        f.write(data)


def read_float_wav(path):
    raw = path.read_bytes()
    pos = 12
    fmt = None
    while pos < len(raw):
        cid = raw[pos:pos + 4]
        size = int.from_bytes(raw[pos + 4:pos + 8], "little")
        body = raw[pos + 8:pos + 8 + size]
        if cid == b"fmt ":
            fmt = (int.from_bytes(body[0:2], "little"), int.from_bytes(body[2:4], "little"),
                   int.from_bytes(body[4:8], "little"))
        if cid == b"data":
            tag, nch, fs = fmt
            assert tag == 3
            x = np.frombuffer(body, dtype="<f4").reshape(-1, nch).T
            return x.astype(np.float64), float(fs)
        pos += 8 + size + (size & 1)
    raise ValueError("no data chunk")


def stable_lines(ssi, min_share=0.4, rel=0.002):
    """Frequencies where pyOMA2's stable poles (Lab == 1) recur in >= min_share of orders."""
    fn, lab = ssi.result.Fn_poles, ssi.result.Lab
    orders = fn.shape[0] if fn.shape[0] > fn.shape[1] else fn.shape[1]
    f = np.sort(fn[lab == 1].ravel())
    f = f[np.isfinite(f) & (f > 0)]
    lines, start = [], 0
    n_orders = len(range(ORDERS[0], ORDERS[1] + 1, ORDER_STEP))
    for k in range(1, len(f) + 1):
        if k == len(f) or f[k] / f[k - 1] - 1 > rel:
            if k - start >= min_share * n_orders:
                lines.append(float(np.median(f[start:k])))
            start = k
    return lines


def run_pyoma2(x, fs, nxseg, sel):
    setup = SingleSetup(x.T.copy(), fs=fs)
    fdd = FDD(name="FDD", nxseg=nxseg, method_SD="per", pov=0.5)
    ssi = SSI(name="SSI", br=BLOCK_ROWS, method="cov", ordmin=ORDERS[0], ordmax=ORDERS[1],
              step=ORDER_STEP)
    setup.add_algorithms(fdd, ssi)
    setup.run_all()
    if sel is None:
        sel = stable_lines(ssi)
    df = fs / nxseg
    setup.mpe("FDD", sel_freq=sel, DF=4 * df)
    setup.mpe("SSI", sel_freq=sel, order_in="find_min")
    order_in = "find_min"
    if len(np.atleast_1d(ssi.result.Fn)) != len(sel):
        # find_min wants every line stable (within 0.05 Hz) at one order; else the top order.
        setup.mpe("SSI", sel_freq=sel, order_in=ORDERS[1])
        order_in = ORDERS[1]
    return {
        "selected_hz": sel,
        "fdd": {"nxseg": nxseg, "frequency_hz": np.asarray(fdd.result.Fn).tolist()},
        "ssi": {
            "order_in": order_in,
            "frequency_hz": np.asarray(ssi.result.Fn).tolist(),
            "zeta": np.asarray(ssi.result.Xi).tolist(),
        },
    }


x, true_hz, phi = synthesize()
synth_path = ROOT / "tests/data/synth/ambient_5dof_500hz.wav"
write_wav(synth_path, x, FS)
xs, fs = read_float_wav(synth_path)
assert fs == FS and np.array_equal(xs.astype(np.float32), x)
synth = run_pyoma2(xs, fs, 2048, None)
synth["true_frequency_hz"] = true_hz.tolist()
synth["true_zeta"] = ZETA

real_path = ROOT / "tests/data/real/pyuff_operational_4ch/operational_4ch.wav"
xr, fsr = read_float_wav(real_path)
real = run_pyoma2(xr, fsr, 4096, None)

doc = {
    "generator": "tests/golden/generate_oma.py",
    "numpy": np.__version__,
    "scipy": scipy.__version__,
    "pyoma2": version("pyoma-2"),
    "seed": SEED,
    "ssi_settings": {"block_rows": BLOCK_ROWS, "orders": list(ORDERS), "order_step": ORDER_STEP,
                     "method": "cov"},
    "synthesized": dict(synth, path="tests/data/synth/ambient_5dof_500hz.wav", fs=FS,
                        duration_s=DURATION_S, k_over_m=K_OVER_M, noise=NOISE),
    "real": dict(real, path="tests/data/real/pyuff_operational_4ch/operational_4ch.wav"),
}
out = HERE / "oma_pyoma2.json"
out.write_text(json.dumps(doc, indent=1) + "\n")
print(json.dumps({k: doc[k] for k in ("synthesized", "real")}, indent=1)[:3000])
