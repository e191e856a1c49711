#!/usr/bin/env python3
"""Golden reference outputs for modalkit's spectral tests, from scipy.signal / numpy.

Run with the pinned environment (CI never runs this; its outputs are committed):

    /work/venv/bin/python tests/golden/generate.py

Writes tests/golden/spectral.json (synthetic signals and every option combination) and
tests/golden/operational_4ch_psd.json (the real 4-channel record, every channel).
Inputs are stored in the JSON, so the Rust tests need no random generator of their own.
Float formatting: Python's repr, which round-trips every float64 exactly.
"""
import json
import pathlib

import numpy as np
import scipy
import scipy.io.wavfile
import scipy.signal as sig

# Pinned versions: the golden values are what these versions compute.
assert np.__version__ == "2.3.5", np.__version__
assert scipy.__version__ == "1.17.1", scipy.__version__

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent
SEED = 20261213

FS = 1000.0
N = 1200

rng = np.random.default_rng(SEED)
t = np.arange(N) / FS
# x: offset + drift + a 123.4 Hz tone + white noise; y: x through a 2nd-order low-pass plus noise
# and a 3-sample delay, so the cross spectrum has a non-trivial phase.
x = 0.5 + 0.8 * t + 2.0 * np.sin(2 * np.pi * 123.4 * t) + rng.standard_normal(N)
b, a = sig.butter(2, 150.0, fs=FS)
y = np.roll(sig.lfilter(b, a, x), 3) + 0.3 * rng.standard_normal(N)

WINDOWS = {
    "rect": "boxcar",
    "hann": "hann",
    "hamming": "hamming",
    "blackman": "blackman",
    "blackmanharris": "blackmanharris",
    "flattop": "flattop",
    "tukey:0.25": ("tukey", 0.25),
}


def scipy_window(name, n, symmetric):
    """The window array scipy uses; fftbins=True is the periodic form."""
    if name.startswith("exponential:tau_samples="):
        tau = float(name.split("=")[1])
        # center=0 gives exp(-n / tau), n = 0..M-1 (scipy needs sym=False with a center).
        return sig.windows.exponential(n, center=0, tau=tau, sym=False)
    if name.startswith("force:"):
        start, width = [int(kv.split("=")[1]) for kv in name.split(":")[1].split(",")]
        w = np.zeros(n)
        w[start:start + width] = 1.0
        return w
    return sig.get_window(WINDOWS[name], n, fftbins=not symmetric)


def floats(v):
    return [float(e) for e in np.asarray(v).ravel()]


def case(cid, n=N, nperseg=100, noverlap=None, nfft=None, window="hann", symmetric=False,
         detrend="constant", scaling="density", average="mean", onesided=True, coherence=False):
    xs, ys = x[:n], y[:n]
    # Named windows go to scipy by name (so its own nperseg capping applies to short records);
    # symmetric and impact windows as arrays.
    if symmetric or window.startswith(("exponential", "force")):
        win = scipy_window(window, nperseg, symmetric)
    else:
        win = WINDOWS[window]
        # scipy must make the same window we compare with.
        assert np.array_equal(sig.get_window(win, min(nperseg, n)),
                              scipy_window(window, min(nperseg, n), False))
    kw = dict(fs=FS, window=win, nperseg=nperseg, noverlap=noverlap, nfft=nfft,
              detrend=False if detrend == "none" else detrend, scaling=scaling,
              average=average, return_onesided=onesided)
    f, pxx = sig.welch(xs, **kw)
    f2, pxy = sig.csd(xs, ys, **kw)
    assert np.array_equal(f, f2)
    out = dict(id=cid, n=n, nperseg=nperseg, noverlap=noverlap, nfft=nfft, window=window,
               symmetric=symmetric, detrend=detrend, scaling=scaling, average=average,
               onesided=onesided, frequency_hz=floats(f), pxx=floats(pxx),
               pxy_re=floats(pxy.real), pxy_im=floats(pxy.imag))
    if coherence:
        ckw = {k: v for k, v in kw.items() if k not in ("scaling", "average", "return_onesided")}
        fc, cxy = sig.coherence(xs, ys, **ckw)
        out["coherence"] = floats(cxy)
    return out


welch_cases = []
for w in WINDOWS:
    for s in ("density", "spectrum"):
        welch_cases.append(case(f"{w}-{s}", window=w, scaling=s))
welch_cases += [
    case("hann-sym", symmetric=True),
    case("flattop-sym-spectrum", window="flattop", symmetric=True, scaling="spectrum"),
    case("exponential", window="exponential:tau_samples=25", detrend="none"),
    case("force", window="force:start=0,width=10", detrend="none"),
    case("odd-nperseg", nperseg=99),
    case("odd-nfft-padded", nperseg=100, nfft=257),
    case("even-nfft-padded", nperseg=100, nfft=256, scaling="spectrum"),
    case("odd-everything", nperseg=63, noverlap=20, nfft=127, window="blackman"),
    case("detrend-none", detrend="none"),
    case("detrend-linear", detrend="linear"),
    case("detrend-linear-odd", detrend="linear", nperseg=77, nfft=80),
    case("noverlap-0", noverlap=0),
    case("noverlap-75", noverlap=75, window="hamming"),
    case("median-odd-k", average="median"),
    case("median-even-k", average="median", noverlap=0, n=1000),
    case("median-spectrum", average="median", scaling="spectrum", window="flattop"),
    case("twosided-even", onesided=False),
    case("twosided-odd", onesided=False, nperseg=99),
    case("short-capped", n=70, nperseg=100),
    case("short-one-segment", n=100, nperseg=100),
    case("short-plus-one", n=101, nperseg=100, noverlap=99),
    case("coherence-hann", coherence=True),
    case("coherence-odd", nperseg=99, nfft=101, window="hamming", coherence=True),
]

windows_out = []
for w in list(WINDOWS) + ["exponential:tau_samples=5", "force:start=2,width=5"]:
    for n in (16, 17, 1):
        for sym in (False, True):
            if w.startswith(("exponential", "force")) and (sym or n == 1):
                continue
            v = scipy_window(w, n, sym)
            windows_out.append(dict(window=w, n=n, symmetric=sym, values=floats(v),
                                    coherent_gain=float(v.sum() / n),
                                    enbw_bins=float(n * (v * v).sum() / v.sum() ** 2)))

# Correlation: numpy.correlate(a, v, 'full')[k + N - 1] = sum_n a[n + k] v[n], k = -(N-1)..N-1.
corr_out = []
for n in (257, 300):
    xa, ya = x[:n], y[:n]
    for demean in (True, False):
        xd = xa - xa.mean() if demean else xa
        yd = ya - ya.mean() if demean else ya
        r_full = np.correlate(xd, xd, "full")
        r_xy = sig.correlate(xd, yd, mode="full", method="direct")
        assert np.allclose(r_full, sig.correlate(xd, xd, mode="full", method="fft"))
        k = np.arange(-(n - 1), n)
        for norm in ("biased", "unbiased", "coeff"):
            if norm == "biased":
                d_auto, d_cross = n, n
            elif norm == "unbiased":
                d_auto = d_cross = n - np.abs(k)
            else:
                d_auto = r_full[n - 1]
                d_cross = np.sqrt(np.dot(xd, xd) * np.dot(yd, yd))
            corr_out.append(dict(n=n, demean=demean, normalization=norm,
                                 lags=[int(v) for v in k],
                                 auto=floats(r_full / d_auto), cross=floats(r_xy / d_cross)))

spec_out = []
for cfg in (dict(window="tukey:0.25", nperseg=128, noverlap=None, nfft=None, scaling="density",
                 detrend="constant"),
            dict(window="hann", nperseg=100, noverlap=50, nfft=128, scaling="spectrum",
                 detrend="linear"),
            dict(window="hann", nperseg=99, noverlap=10, nfft=None, scaling="density",
                 detrend="none")):
    f, tt, sxx = sig.spectrogram(x, fs=FS, window=WINDOWS[cfg["window"]], nperseg=cfg["nperseg"],
                                 noverlap=cfg["noverlap"], nfft=cfg["nfft"],
                                 detrend=False if cfg["detrend"] == "none" else cfg["detrend"],
                                 scaling=cfg["scaling"], mode="psd")
    # power as one row per time, as modalkit's JSON
    spec_out.append(dict(cfg, frequency_hz=floats(f), time_s=floats(tt),
                         power=[floats(row) for row in sxx.T]))

doc = dict(generator="tests/golden/generate.py", numpy=np.__version__, scipy=scipy.__version__,
           seed=SEED, fs=FS, x=floats(x), y=floats(y), welch=welch_cases, windows=windows_out,
           correlation=corr_out, spectrogram=spec_out)
(HERE / "spectral.json").write_text(json.dumps(doc, separators=(",", ":")))

# The real record: float32 samples, converted to float64 before analysis (scipy would otherwise
# return complex64/float32 precision for float32 input).
wav = ROOT / "tests/data/real/pyuff_operational_4ch/operational_4ch.wav"
fs_wav, data = scipy.io.wavfile.read(wav)
assert data.dtype == np.float32 and data.shape[1] == 4
real = []
for nperseg in (4096, 1000):
    f, p = sig.welch(data.astype(np.float64), fs=fs_wav, window="hann", nperseg=nperseg, axis=0)
    real.append(dict(nperseg=nperseg, window="hann", detrend="constant", scaling="density",
                     frequency_hz=floats(f), psd=[floats(p[:, c]) for c in range(4)]))
(HERE / "operational_4ch_psd.json").write_text(json.dumps(
    dict(generator="tests/golden/generate.py", numpy=np.__version__, scipy=scipy.__version__,
         file="tests/data/real/pyuff_operational_4ch/operational_4ch.wav", sample_rate_hz=fs_wav,
         cases=real), separators=(",", ":")))
print("wrote", HERE / "spectral.json", "and", HERE / "operational_4ch_psd.json")
