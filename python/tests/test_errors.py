"""Bad input raises modalkit's exceptions with a hint; the interpreter never crashes."""

import warnings

import numpy as np
import pytest

import modalkit

FS = 1000.0
X = np.sin(2 * np.pi * 50 * np.arange(4096) / FS)


@pytest.mark.parametrize("fn", [modalkit.psd, modalkit.spectrogram, modalkit.autocorr, modalkit.check, modalkit.damping])
@pytest.mark.parametrize(
    "x,exc",
    [
        (np.array(["a", "b"]), modalkit.InputError),
        (np.zeros(8, dtype=complex), modalkit.InputError),
        (np.array(1.0), modalkit.InputError),
        (np.zeros((2, 2, 2)), modalkit.InputError),
        (np.zeros(0), modalkit.InputError),
    ],
)
def test_bad_arrays(fn, x, exc):
    with pytest.raises(exc) as e:
        fn(x, FS)
    assert str(e.value)
    assert hasattr(e.value, "hint")


@pytest.mark.parametrize("fs", [0.0, -1.0, float("nan"), float("inf")])
@pytest.mark.parametrize("fn", [modalkit.psd, modalkit.spectrogram, modalkit.autocorr, modalkit.check, modalkit.damping])
def test_bad_fs(fn, fs):
    with pytest.raises(modalkit.SettingError) as e:
        fn(X, fs)
    assert "`fs`" in str(e.value) and e.value.hint


def test_nan_sample_names_the_sample():
    x = X.copy()
    x[1234] = np.nan
    with pytest.raises(modalkit.InputError) as e:
        modalkit.psd(x, FS, nperseg=256)
    assert "sample 1234" in str(e.value)
    with pytest.raises(modalkit.InputError):
        modalkit.damping(x, FS)
    with pytest.raises(modalkit.InputError):
        modalkit.csd(x, X, FS, nperseg=256)


def test_settings_errors_carry_hints():
    with pytest.raises(modalkit.SettingError) as e:
        modalkit.psd(X, FS, nperseg=256, noverlap=256)
    assert "noverlap" in str(e.value) and e.value.hint
    with pytest.raises(modalkit.SettingError):
        modalkit.psd(X, FS, window="kaiser")
    with pytest.raises(modalkit.SettingError):
        modalkit.psd(X, FS, nperseg=-3)
    with pytest.raises(modalkit.InputError) as e:
        modalkit.alias(100, -5)
    assert "-5" in str(e.value)


def test_errors_are_one_family():
    assert issubclass(modalkit.SettingError, modalkit.InputError)
    assert issubclass(modalkit.InputError, modalkit.ModalkitError)
    assert issubclass(modalkit.AnalysisError, modalkit.ModalkitError)


def test_no_decay_is_an_analysis_error():
    rng = np.random.default_rng(1)
    with pytest.raises(modalkit.ModalkitError) as e:
        modalkit.damping(rng.standard_normal(5000), FS)
    assert e.value.hint


def test_read_missing_file(tmp_path):
    with pytest.raises(modalkit.InputError) as e:
        modalkit.read(tmp_path / "nope.csv")
    assert "nope.csv" in str(e.value)
    bad = tmp_path / "bad.csv"
    bad.write_text("t,a\n0,1\n0.001,x\n")
    with pytest.raises(modalkit.InputError) as e:
        modalkit.read(bad)
    assert "line 3" in str(e.value)


def test_warnings_carry_codes():
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = modalkit.psd(X[:300], FS, nperseg=1024)
    codes = {x.message.code for x in w if isinstance(x.message, modalkit.ModalkitWarning)}
    assert "nperseg-reduced" in codes
    assert codes == {x["code"] for x in r.warnings}
    assert r.settings["nperseg"] == 300
