"""modalkit vs scipy.signal on the same arrays, to 1e-9 relative (as the Rust golden tests)."""

import numpy as np
import pytest
import scipy.signal as ss

import modalkit

RTOL = 1e-9


def close(a, b, rtol=RTOL):
    """Relative to the largest value (lines far below it carry rounding only)."""
    a = np.asarray(a)
    b = np.asarray(b)
    assert a.shape == b.shape, (a.shape, b.shape)
    scale = np.max(np.abs(b))
    assert np.max(np.abs(a - b)) <= rtol * scale, np.max(np.abs(a - b)) / scale


@pytest.fixture
def signals():
    """A noisy two-mode response and a related force, with drift (real-world properties)."""
    rng = np.random.default_rng(7)
    fs = 2048.0
    t = np.arange(20_000) / fs
    f = rng.standard_normal(t.size)
    b, a = ss.butter(2, [80 / (fs / 2), 120 / (fs / 2)], "bandpass")
    x = ss.lfilter(b, a, f) + 0.3 * np.sin(2 * np.pi * 50 * t) + 0.01 * t + 0.05 * rng.standard_normal(t.size)
    return fs, f, x


@pytest.mark.parametrize(
    "kw",
    [
        dict(nperseg=1024),
        dict(nperseg=1000, noverlap=300, nfft=2048, window="hamming", detrend="linear"),
        dict(nperseg=512, window="flattop", scaling="spectrum", average="median"),
        dict(nperseg=256, window="boxcar", detrend=False),
        dict(nperseg=777, window=("tukey", 0.25)),
    ],
)
def test_psd_equals_welch(signals, kw):
    fs, _, x = signals
    r = modalkit.psd(x, fs, **kw)
    f, p = ss.welch(x, fs, **kw)
    close(r.frequency_hz, f)
    close(r.psd, p)
    assert r.psd.ndim == 1 and r.settings["nperseg"] == kw["nperseg"]


def test_psd_two_channels_rows(signals):
    fs, f, x = signals
    r = modalkit.psd(np.vstack([f, x]), fs, nperseg=2048)
    _, p = ss.welch(np.vstack([f, x]), fs, nperseg=2048, axis=-1)
    assert r.psd.shape == p.shape == (2, 1025)
    close(r.psd[0], p[0])
    close(r.psd[1], p[1])
    assert [c["name"] for c in r.channels] == ["x1", "x2"]


@pytest.mark.parametrize("kw", [dict(nperseg=1024), dict(nperseg=500, noverlap=100, window="blackman")])
def test_csd_and_coherence_equal_scipy(signals, kw):
    fs, f, x = signals
    r = modalkit.csd(f, x, fs, **kw)
    fr, pxy = ss.csd(f, x, fs, **kw)
    close(r.frequency_hz, fr)
    assert np.iscomplexobj(r.csd)
    close(r.csd, pxy)
    c = modalkit.coherence(f, x, fs, **kw)
    _, cxy = ss.coherence(f, x, fs, **kw)
    close(c.coherence, cxy)


@pytest.mark.parametrize("kw", [dict(nperseg=256), dict(nperseg=512, noverlap=400, window="hamming", nfft=1024)])
def test_spectrogram_equals_scipy(signals, kw):
    fs, _, x = signals
    r = modalkit.spectrogram(x, fs, **kw)
    # modalkit's defaults are its psd's (hann, half overlap); scipy's spectrogram defaults to
    # ('tukey', 0.25) and nperseg // 8: name them for scipy.
    full = {"window": "hann", "noverlap": kw["nperseg"] // 2, **kw}
    f, t, sxx = ss.spectrogram(x, fs, **full)
    assert r.settings["noverlap"] == full["noverlap"]
    close(r.frequency_hz, f)
    close(r.time_s, t)
    close(r.power.T, sxx)


def test_autocorr_equals_numpy(signals):
    fs, _, x = signals
    r = modalkit.autocorr(x, fs, normalization="biased", max_lag=0.05)
    xm = x - x.mean()
    n = x.size
    full = np.correlate(xm, xm, "full")[n - 1:] / n
    lags = r.lag_s
    k = np.round(lags * fs).astype(int)
    nonneg = k >= 0
    close(r.autocorrelation[nonneg], full[k[nonneg]], rtol=1e-9)
