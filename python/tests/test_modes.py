"""modalkit.modes against the CLI's JSON (tests/snapshots/modes_*.json, kept equal to
`modalkit modes ... --json` by the Rust snapshot test): on recordings read into memory (the FRF
step runs first), on FRF files, by peak picking and by LSCF; on an FRF result of
modalkit.frf; and the refusals, with the setting named as the Python argument."""

import pickle
import warnings

import numpy as np
import pytest

import modalkit
from test_cli import body, same, snapshot

VTB_WAV = "tests/data/real/vtb_analyzer_impact/case1_time.wav"
UFF_FRF = "tests/data/uff/written_by_modalkit/frf_ascii_double.uff"

# (snapshot, recording, Python arguments), each case's command line in tests/snapshots.rs.
RECORDING_CASES = [
    # modes data/hammer_3dof.csv --input force --output all
    ("modes_example_hammer", "data/hammer_3dof.csv", dict(input="force")),
    # ... --output acc1,acc2 --indicator sum --fmax 100 --max-modes 2
    (
        "modes_example_hammer_sum",
        "data/hammer_3dof.csv",
        dict(input="force", output=["acc1", "acc2"], indicator="sum", fmax=100, max_modes=2),
    ),
    # modes data/vtb_impact_case1.csv --input chan1 --output chan2
    ("modes_example_vtb", "data/vtb_impact_case1.csv", dict(input="chan1", output=["chan2"])),
    # modes {VTB}/case1_time.wav --input 1 --output 2 --window force-exponential
    ("modes_real_vtb_case1_wav", VTB_WAV, dict(input=1, output=[2], window="force-exponential")),
    # modes data/hammer_3dof.csv --input force --output all --method lscf
    ("modes_example_hammer_lscf", "data/hammer_3dof.csv", dict(input="force", method="lscf")),
]


def quiet(f, *a, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", modalkit.ModalkitWarning)
        return f(*a, **kw)


@pytest.mark.parametrize("case, path, kw", RECORDING_CASES, ids=[c[0] for c in RECORDING_CASES])
def test_modes_on_a_recording_as_cli(root, case, path, kw):
    cli = snapshot(root, case)
    r = quiet(modalkit.modes, modalkit.read(root / path), **kw)
    same(body(r.to_dict()), body(cli))
    same(r.settings, cli["settings"])
    assert [w["code"] for w in r.warnings] == [w["code"] for w in cli["warnings"]]
    # The same from the file itself (the command's own reading).
    f = quiet(modalkit.modes, root / path, **kw)
    same(body(f.to_dict()), body(cli))
    assert len(f.input) == 1 and len(f.input[0]["sha256"]) == 64


@pytest.mark.parametrize(
    "case, kw",
    [("modes_uff_frf", {}), ("modes_uff_frf_lscf", dict(method="lscf", orders=(2, 20)))],
    ids=["modes_uff_frf", "modes_uff_frf_lscf"],
)
def test_modes_on_an_frf_file_as_cli(root, case, kw):
    cli = snapshot(root, case)
    r = quiet(modalkit.modes, str(root / UFF_FRF), **kw)
    same(body(r.to_dict()), body(cli))
    same(r.settings, cli["settings"])
    assert [w["code"] for w in r.warnings] == [w["code"] for w in cli["warnings"]]


def test_modes_of_the_example_hit_the_truth(root):
    # data/README.md: the example structure's modes are 19.233, 43.297 and 61.240 Hz with
    # zeta 0.02, 0.015, 0.01 (the SDOF fit is the headline damping).
    r = quiet(modalkit.modes, modalkit.read(root / "data" / "hammer_3dof.csv"), input="force")
    f = [m["frequency_hz"] for m in r.modes]
    z = [m["zeta"] for m in r.modes]
    np.testing.assert_allclose(f, [19.233, 43.297, 61.240], atol=5e-4)
    np.testing.assert_allclose(z, [0.01998, 0.01500, 0.01000], atol=5e-5)


def test_modes_on_an_frf_result_equals_modes_on_the_recording(root):
    rec = modalkit.read(root / "data" / "hammer_3dof.csv")
    on_rec = quiet(modalkit.modes, rec, input="force")
    h = quiet(modalkit.frf, rec, input="force")
    on_frf = quiet(modalkit.modes, h)
    assert on_frf.settings["source"] == "frf-csv"
    for a, b in zip(on_rec.modes, on_frf.modes, strict=True):
        for k in ("frequency_hz", "zeta", "zeta_half_power", "zeta_fit"):
            assert a[k] == b[k], k
    lscf = quiet(modalkit.modes, h, method="lscf")
    np.testing.assert_allclose(
        [m["frequency_hz"] for m in lscf.modes], [19.233, 43.297, 61.240], rtol=1e-3
    )
    # Pickled (as Dask sends it), the document travels but the native FRF does not.
    back = pickle.loads(pickle.dumps(h))
    np.testing.assert_array_equal(back.h1, h.h1)
    assert "_frf" not in back.to_dict()
    with pytest.raises(modalkit.InputError) as e:
        modalkit.modes(back)
    assert "pickled" in str(e.value) and e.value.hint


def test_modes_on_force_and_response_arrays(root):
    rec = modalkit.read(root / "data" / "hammer_3dof.csv")
    a = quiet(modalkit.modes, rec, input="force")
    i = rec.channels.index("force")
    others = [k for k in range(len(rec.channels)) if k != i]
    b = quiet(
        modalkit.modes, rec.data[i], rec.data[others], rec.fs,
        names=[rec.channels[i]] + [rec.channels[k] for k in others],
        units=[rec.units[i]] + [rec.units[k] for k in others],
    )
    assert [m["frequency_hz"] for m in a.modes] == [m["frequency_hz"] for m in b.modes]


def test_modes_refusals_name_the_python_argument(root):
    rec = modalkit.read(root / "data" / "hammer_3dof.csv")
    with pytest.raises(modalkit.SettingError) as e:
        modalkit.modes(rec)
    assert "`input`" in str(e.value) and e.value.hint
    with pytest.raises(modalkit.InputError) as e:
        modalkit.modes(rec, input="nope")
    assert "nope" in str(e.value) and "acc1" in str(e.value)  # the channels it has
    with pytest.raises(modalkit.SettingError) as e:
        modalkit.modes(rec, input="force", method="ransac")
    assert "`method`" in str(e.value)
    with pytest.raises(modalkit.SettingError) as e:
        modalkit.modes(rec, input="force", indicator="max")
    assert "`indicator`" in str(e.value)
    with pytest.raises(modalkit.SettingError) as e:
        modalkit.modes(rec, input="force", fmin=-1.0)
    assert "`fmin`" in str(e.value) and "--" not in str(e.value)
    with pytest.raises(modalkit.InputError):
        modalkit.modes(rec.data[0])  # no responses
    x = rec.data.copy()
    x[1, 100] = np.nan
    with pytest.raises(modalkit.InputError) as e:
        modalkit.modes(x[0], x[1:], rec.fs)
    assert "not finite" in str(e.value) and "response1" in str(e.value) and e.value.hint
    with pytest.raises(modalkit.InputError):
        modalkit.modes(str(root / "data" / "no_such_file.csv"), input="force")
