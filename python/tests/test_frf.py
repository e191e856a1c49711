"""modalkit.frf on arrays in memory against the CLI's JSON (tests/snapshots/frf_*.json, kept
equal to `modalkit frf ... --json` by the Rust snapshot test) on the example hammer record
and the real VTB impact record, plus the refusals."""

import warnings

import numpy as np
import pytest

import modalkit
from test_cli import body, same, snapshot

VTB = "tests/data/real/vtb_analyzer_impact/case1_time.wav"


def without_sources(doc):
    # The hit log names the file; from numpy arrays there is none.
    doc = dict(doc)
    doc["hits"] = [{k: v for k, v in h.items() if k != "source"} for h in doc["hits"]]
    return doc


CASES = [
    ("frf_example_hammer", "data/hammer_3dof.csv", dict(input="force")),
    (
        "frf_example_hammer_h2_exp",
        "data/hammer_3dof.csv",
        dict(input="force", output=["acc1", "acc3"], estimator="h2", window="force-exponential"),
    ),
    (
        "frf_example_hammer_mobility",
        "data/hammer_3dof.csv",
        dict(input="force", output=["acc2"], form="mobility", modes_hz=[19, 43, 61, 300]),
    ),
    (
        "frf_example_hammer_random",
        "data/hammer_3dof.csv",
        dict(input="force", output=["acc1"], nperseg=1024),
    ),
    # The CLI runs this float32 WAV in single precision (`--precision auto`).
    ("frf_real_vtb_case1_wav", VTB, dict(input=1, output=[2], precision="f32")),
]


@pytest.mark.parametrize("case, path, kw", CASES, ids=[c[0] for c in CASES])
def test_frf_as_cli(root, case, path, kw):
    cli = snapshot(root, case)
    rec = modalkit.read(root / path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", modalkit.ModalkitWarning)
        r = modalkit.frf(rec, **kw)
    same(without_sources(body(r.to_dict())), without_sources(body(cli)))
    same(r.settings, cli["settings"])
    assert {w["code"] for w in r.warnings} == {w["code"] for w in cli["warnings"]}
    # The complex arrays are the document's re/im pairs.
    for i, o in enumerate(r.frf):
        np.testing.assert_array_equal(r.h1[i], o["h1"]["re"] + 1j * o["h1"]["im"])
        np.testing.assert_array_equal(r.coherence[i], o["coherence"])


def test_frf_on_force_and_response_arrays(root):
    # frf(force, responses, fs) on plain arrays gives the same FRFs as on the Recording.
    rec = modalkit.read(root / "data" / "hammer_3dof.csv")
    a = modalkit.frf(rec, input="force")
    i = rec.channels.index("force")
    others = [k for k in range(len(rec.channels)) if k != i]
    b = modalkit.frf(
        rec.data[i], rec.data[others], rec.fs,
        names=[rec.channels[i]] + [rec.channels[k] for k in others],
        units=[rec.units[i]] + [rec.units[k] for k in others],
    )
    np.testing.assert_array_equal(a.h1, b.h1)
    np.testing.assert_array_equal(a.frequency_hz, b.frequency_hz)
    assert [h["start_s"] for h in a.hits] == [h["start_s"] for h in b.hits]
    assert b.frf[0]["unit"] == a.frf[0]["unit"] and b.hits_accepted == a.hits_accepted


def test_frf_refusals(root):
    rec = modalkit.read(root / "data" / "hammer_3dof.csv")
    f = rec.data[0]
    with pytest.raises(modalkit.AnalysisError) as e:
        # Noise only: no hit on the "force" channel.
        modalkit.frf(np.random.default_rng(0).standard_normal(4096), f[:4096], 1000.0)
    assert e.value.hint and "trigger" in e.value.hint
    with pytest.raises(modalkit.InputError):
        modalkit.frf(f, f[:-1], rec.fs)
    with pytest.raises(modalkit.SettingError):
        modalkit.frf(rec, input="force", window="force-exponential", nperseg=1024)
    with pytest.raises(modalkit.SettingError):
        modalkit.frf(rec, input="force", estimator="h3")
    with pytest.raises(modalkit.InputError):
        modalkit.frf(rec, input="nope")
    with pytest.raises(modalkit.SettingError):
        modalkit.frf(rec)
