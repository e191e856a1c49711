"""modalkit (Python) vs the CLI's JSON on the example data: the committed snapshots in
tests/snapshots are `modalkit <command> --json` on data/; the same file read with
modalkit.read and analysed from numpy must give the same numbers."""

import json
import re

import numpy as np
import pytest

import modalkit

# Envelope fields that name the input rather than the result.
ENVELOPE = {"input", "modalkit_version", "settings", "warnings"}


def snapshot(root, name):
    return json.loads((root / "tests" / "snapshots" / f"{name}.json").read_text())


def same(py, cli, path="", rtol=1e-12):
    """Every number in the CLI document equals the Python one (NaN as null)."""
    if isinstance(cli, dict) and set(cli) == {"array_digest"}:
        # The snapshots keep long arrays as a digest: length, ends and moments.
        d = cli["array_digest"]
        a = np.asarray(py, dtype=float).ravel()
        assert a.size == d["len"], path
        same(a[:4], d["first"], path + ".first", rtol)
        same(a[-4:], d["last"], path + ".last", rtol)
        v = a[np.isfinite(a)]
        for k, x in (("min", v.min()), ("max", v.max()), ("sum", v.sum()), ("sum_sq", (v * v).sum())):
            assert x == pytest.approx(d[k], rel=1e-9, abs=1e-300), f"{path}.{k}"
    elif isinstance(cli, dict):
        assert isinstance(py, dict), path
        for k, v in cli.items():
            assert k in py, f"{path}.{k} missing"
            same(py[k], v, f"{path}.{k}", rtol)
    elif isinstance(cli, list) and cli and all(isinstance(v, (int, float)) or v is None for v in cli):
        a = np.asarray(py, dtype=float)
        b = np.array([np.nan if v is None else v for v in cli], dtype=float)
        assert a.shape == b.shape, path
        np.testing.assert_allclose(a, b, rtol=rtol, atol=0, equal_nan=True, err_msg=path)
    elif isinstance(cli, list):
        py = list(py)
        assert len(py) == len(cli), path
        for i, (p, c) in enumerate(zip(py, cli)):
            same(p, c, f"{path}[{i}]", rtol)
    elif isinstance(cli, float):
        assert py == pytest.approx(cli, rel=rtol, abs=0) or (cli != cli and py != py), path
    elif cli is None:
        assert py is None or (isinstance(py, float) and py != py), path
    else:
        assert py == cli, path


def body(doc):
    return {k: v for k, v in doc.items() if k not in ENVELOPE}


# Lists whose entries carry texts that name settings (warnings, notes, check findings, the
# report's plan), and the fields of an entry that hold such texts.
TEXT_LISTS = {"warnings", "notes", "findings", "plan"}
TEXT_FIELDS = {"message", "hint", "reason", "change"}


def as_python(doc):
    """A CLI document with its warning texts worded as the package words them: the library
    names settings in backticks, the CLI shows them as flags (``--frame``) and Python as its
    argument names (```frame```)."""
    flag = re.compile(r"(?<![\w-])--([a-z][a-z0-9-]*[a-z0-9])")

    def text(t):
        return flag.sub(lambda m: "`" + m.group(1).replace("-", "_") + "`", t)

    if isinstance(doc, dict):
        out = {}
        for k, v in doc.items():
            if k in TEXT_LISTS and isinstance(v, list):
                v = [
                    {f: text(x) if f in TEXT_FIELDS and isinstance(x, str) else x for f, x in w.items()}
                    if isinstance(w, dict) else w
                    for w in v
                ]
            out[k] = as_python(v)
        return out
    if isinstance(doc, list):
        return [as_python(v) for v in doc]
    return doc


def test_read_gives_the_file(root):
    rec = modalkit.read(root / "data" / "hammer_3dof.csv")
    assert rec.data.dtype == np.float64 and rec.data.shape[0] == len(rec.channels)
    assert rec.channels[0] == "force" and rec.fs > 0


def test_psd_as_cli(root):
    cli = snapshot(root, "psd_example_decay_median")
    rec = modalkit.read(root / "data" / "decay_sdof.csv")
    r = modalkit.psd(rec, average="median", window="flattop", scaling="spectrum")
    same(body(r.to_dict()), body(cli))
    for k in ("nperseg", "noverlap", "nfft", "averages", "enbw_hz", "df_hz"):
        assert r.settings[k] == cli["settings"][k]


def test_autocorr_as_cli(root):
    cli = snapshot(root, "autocorr_example_vtb_coeff")
    rec = modalkit.read(root / "data" / "vtb_impact_case1.csv")
    r = modalkit.autocorr(rec, normalization="coeff", max_lag=0.5)
    same(body(r.to_dict()), body(cli))


def test_spectrogram_as_cli(root):
    cli = snapshot(root, "spectrogram_example_hammer")
    rec = modalkit.read(root / "data" / "hammer_3dof.csv")
    i = rec.channels.index("acc1")
    r = modalkit.spectrogram(rec.data[i], rec.fs, nperseg=256, name="acc1", unit=rec.units[i])
    same(body(r.to_dict()), body(cli))


@pytest.mark.parametrize("name,kw", [("check_example_hammer", {}), ("check_example_decay", {"time_domain": True})])
def test_check_as_cli(root, name, kw):
    cli = snapshot(root, name)
    rec = modalkit.read(root / cli["input"]["path"])
    with pytest.warns() if cli["warnings"] else _nothing():
        r = modalkit.check(rec, **kw)
    same(body(r.to_dict()), body(cli))


def test_alias_as_cli(root):
    cli = snapshot(root, "alias_below_nyquist_bits")
    r = modalkit.alias(120, 1000, bits=16, full_scale=10)
    same(body(r.to_dict()), body(cli))


@pytest.mark.parametrize(
    "name,kw",
    [
        ("damping_example_decay", {}),
        ("damping_example_decay_mass", dict(mass=2, stiffness=80000, cycles=5)),
        ("damping_example_hammer_band", dict(channel="acc1", start=0.21, end=2.8, band=(15, 25))),
        ("damping_example_hammer_all_modes", dict(channel="acc1", start=0.21, end=2.8, all_modes=True)),
    ],
)
def test_damping_as_cli(root, name, kw):
    cli = snapshot(root, name)
    rec = modalkit.read(root / cli["input"][0]["path"])
    r = modalkit.damping(rec, **kw)
    same(body(r.to_dict()), body(cli))
    assert [w["code"] for w in r.warnings] == [w["code"] for w in cli["warnings"]]


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *a):
        return False


def test_psd_document_is_built_on_first_use_and_travels_whole(root):
    # The arrays are there at once; the rest of the document (built on first use) agrees with
    # them, and a pickled result (as Dask sends it between workers) carries the whole document.
    import pickle

    rec = modalkit.read(root / "data" / "decay_sdof.csv")
    r = modalkit.psd(rec, nperseg=1024)
    assert "settings" not in vars(r) and "frequency_hz" in vars(r)
    again = pickle.loads(pickle.dumps(r))
    d = r.to_dict()
    assert d["settings"]["nperseg"] == 1024 and d["command"] == "psd"
    np.testing.assert_array_equal(d["channels"][0]["psd"], r.psd)
    assert set(again.to_dict()) == set(d)
    np.testing.assert_array_equal(again.psd, r.psd)
    with pytest.raises(AttributeError):
        r.no_such_field
    c = modalkit.coherence(rec.data[0], rec.data[0][::-1].copy(), rec.fs, nperseg=512)
    np.testing.assert_array_equal(c.coherence, c.cross[0]["coherence"])
