"""Every keyword that takes a name (window, method, indicator, ...) is parsed by the library's
own parser, as the command line's flag is: a wrong name raises SettingError naming the Python
keyword and listing the names it takes, and the names it takes today still work."""

import numpy as np
import pytest

import modalkit

HAMMER = "data/hammer_3dof.csv"
SYNTH = "tests/data/synth/ambient_5dof_500hz.wav"

FS = 1000.0
X = np.sin(2 * np.pi * 50 * np.arange(4096) / FS)


def hammer(root):
    return modalkit.read(root / HAMMER)


def synth(root):
    return modalkit.read(root / SYNTH)


# (keyword, a call with a wrong name for it, the accepted names the message must list)
BAD = [
    ("format", lambda root: modalkit.read(root / HAMMER, format="xls"), ["csv", "wav", "uff"]),
    ("window", lambda root: modalkit.psd(X, FS, window="welch"), ["hann", "flattop", "tukey"]),
    ("detrend", lambda root: modalkit.psd(X, FS, detrend="quadratic"), ["constant", "linear", "none"]),
    ("scaling", lambda root: modalkit.psd(X, FS, scaling="power"), ["density", "spectrum"]),
    ("average", lambda root: modalkit.psd(X, FS, average="mode"), ["mean", "median"]),
    (
        "normalization",
        lambda root: modalkit.autocorr(X, FS, normalization="full"),
        ["biased", "unbiased", "coeff"],
    ),
    ("estimator", lambda root: modalkit.frf(hammer(root), input="force", estimator="h3"), ["h1", "h2"]),
    (
        "excitation",
        lambda root: modalkit.frf(hammer(root), input="force", excitation="sweep"),
        ["impact", "random"],
    ),
    (
        "window",
        lambda root: modalkit.frf(hammer(root), input="force", window="welch"),
        ["force-exponential", "none", "hann"],
    ),
    (
        "form",
        lambda root: modalkit.frf(hammer(root), input="force", form="compliance"),
        ["receptance", "mobility", "accelerance"],
    ),
    (
        "precision",
        lambda root: modalkit.frf(hammer(root), input="force", precision="f16"),
        ["f32", "f64", "auto"],
    ),
    ("method", lambda root: modalkit.modes(hammer(root), input="force", method="ransac"), ["peak", "lscf"]),
    ("indicator", lambda root: modalkit.modes(hammer(root), input="force", indicator="max"), ["svd", "sum"]),
    ("estimator", lambda root: modalkit.modes(hammer(root), input="force", estimator="hv"), ["h1", "h2"]),
    (
        "window",
        lambda root: modalkit.modes(hammer(root), input="force", window="hamming"),
        ["none", "force-exponential", "hann"],
    ),
    ("method", lambda root: modalkit.oma(synth(root), method="lscf"), ["fdd", "efdd", "ssi"]),
    ("window", lambda root: modalkit.oma(synth(root), window="welch"), ["hann", "flattop"]),
]


@pytest.mark.parametrize("keyword,call,names", BAD, ids=[f"{i}-{k}" for i, (k, _, _) in enumerate(BAD)])
def test_a_wrong_name_names_the_keyword_and_the_names(root, keyword, call, names):
    with pytest.raises(modalkit.SettingError) as e:
        call(root)
    text = str(e.value)
    assert text.startswith(f"`{keyword}`"), text
    for name in names:
        assert name in text, (name, text)
    # The library's message, said once (the wrong value is not repeated before it).
    assert text.count("'") == 2, text


@pytest.mark.filterwarnings("ignore")
def test_the_names_taken_before_still_work(root):
    rec = hammer(root)
    # modes: the indicator's two spellings, both methods, the three impact windows.
    for indicator in ("svd", "first-singular-value", "sum"):
        modalkit.modes(rec, input="force", indicator=indicator, max_modes=1)
    modalkit.modes(rec, input="force", method="lscf", max_modes=1)
    for window in ("none", "force-exponential", "hann"):
        modalkit.modes(rec, input="force", window=window, max_modes=1)
    # frf: the form's names, inertance being accelerance.
    for form in ("receptance", "mobility", "accelerance", "inertance"):
        modalkit.frf(rec, input="force", form=form)
    # read: the three formats it listed.
    assert modalkit.read(root / HAMMER, format="csv").fs == rec.fs
    assert modalkit.read(root / SYNTH, format="wav").fs > 0
    # oma: the three methods (ssi takes its own orders).
    s = synth(root)
    for method in ("fdd", "efdd"):
        modalkit.oma(s, method=method)
    modalkit.oma(s, method="ssi", orders=(2, 20))
