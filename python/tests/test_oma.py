"""modalkit.oma on arrays in memory against the CLI's JSON on the real operational record
(tests/snapshots/oma_real_*.json, kept equal to `modalkit oma ... --json` by the Rust snapshot
test) and against pyOMA2 (tests/golden/oma_pyoma2.json) on the synthesized and real records."""

import json
import warnings

import numpy as np
import pytest

import modalkit
from test_cli import body, same, snapshot

REAL = "tests/data/real/pyuff_operational_4ch/operational_4ch.wav"
SYNTH = "tests/data/synth/ambient_5dof_500hz.wav"


def golden(root):
    return json.loads((root / "tests" / "golden" / "oma_pyoma2.json").read_text())


@pytest.mark.parametrize(
    "case, kw",
    [
        ("oma_real_operational_ssi", dict(method="ssi")),
        ("oma_real_operational_efdd", dict(nperseg=4096, band=(20, 1000))),
    ],
)
def test_oma_as_cli_on_the_real_record(root, case, kw):
    cli = snapshot(root, case)
    rec = modalkit.read(root / REAL)
    with warnings.catch_warnings(record=True) as raised:
        warnings.simplefilter("always")
        r = modalkit.oma(rec, **kw)
    same(body(r.to_dict()), body(cli))
    same(r.settings, cli["settings"])
    codes = [w["code"] for w in cli["warnings"]]
    assert [w["code"] for w in r.warnings] == codes
    assert [w.message.code for w in raised if isinstance(w.message, modalkit.ModalkitWarning)] == codes
    assert r.modes, "the record has a mode near 182 Hz"


def test_oma_agrees_with_pyoma2(root):
    g = golden(root)
    rec = modalkit.read(root / SYNTH)
    ssi = modalkit.oma(rec, method="ssi")
    fdd = modalkit.oma(rec.data, rec.fs, method="fdd", nperseg=2048)
    f_ssi = np.array([m["frequency_hz"] for m in ssi.modes])
    f_fdd = np.array([m["frequency_hz"] for m in fdd.modes])
    for t in g["synthesized"]["true_frequency_hz"]:
        assert np.min(np.abs(f_ssi / t - 1)) < 0.005, (t, f_ssi)
    for p in g["synthesized"]["ssi"]["frequency_hz"]:
        assert np.min(np.abs(f_ssi / p - 1)) < 0.005, (p, f_ssi)
    # pyOMA2's FDD gives the nearest line: within 0.5 % or half a line spacing.
    df = 500.0 / 2048
    for p in g["synthesized"]["fdd"]["frequency_hz"]:
        assert np.min(np.abs(f_fdd - p)) <= max(0.005 * p, 0.5 * df + 1e-9), (p, f_fdd)
    assert all(m["zeta"] is None for m in fdd.modes)
    assert all(0 < m["zeta"] < 0.05 for m in ssi.modes)
    real = modalkit.oma(modalkit.read(root / REAL), method="ssi")
    for p in g["real"]["ssi"]["frequency_hz"]:
        assert any(abs(m["frequency_hz"] / p - 1) < 0.005 for m in real.modes), p


def test_oma_references_by_name_and_number(root):
    rec = modalkit.read(root / SYNTH)
    a = modalkit.oma(rec, method="ssi", references=[rec.channels[0], 3], orders=(2, 60))
    assert a.settings["ssi"]["references"] == [rec.channels[0], rec.channels[2]]
    assert list(a.settings["ssi"]["orders"]) == [2, 60] and a.modes


def test_oma_refuses_bad_input(root):
    rec = modalkit.read(root / SYNTH)
    with pytest.raises(modalkit.SettingError) as e:
        modalkit.oma(rec, method="ssi", block_rows=1)
    assert "block_rows" in str(e.value) and e.value.hint
    with pytest.raises(modalkit.SettingError):
        modalkit.oma(rec, method="lscf")
    with pytest.raises(modalkit.SettingError):
        modalkit.oma(rec, band=(300, 100))
    with pytest.raises(modalkit.SettingError):
        modalkit.oma(rec, method="ssi", references=["nope"])
    bad = rec.data.copy()
    bad[1, 100] = np.nan
    for method in ("efdd", "ssi"):
        with pytest.raises(modalkit.InputError) as e:
            modalkit.oma(bad, rec.fs, method=method)
        assert "not finite" in str(e.value), method
