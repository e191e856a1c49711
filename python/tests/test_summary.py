"""Result.summary() is the text the CLI prints, byte for byte: tests/text/*.txt are the CLI's
stdout on the example data (kept equal to it by the Rust test tests/text_tables.rs), and the
same analyses from Python must give the same text."""

import pickle
import warnings

import pytest

import modalkit


def cli_text(root, case):
    return (root / "tests" / "text" / f"{case}.txt").read_text()


@pytest.fixture
def at_root(root, monkeypatch):
    # The CLI cases name their files relative to the crate root; so do these.
    monkeypatch.chdir(root)
    return root


def quiet(f, *args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return f(*args, **kw)


def test_psd_summary_is_the_cli_text(at_root):
    r = quiet(modalkit.psd, modalkit.read("data/vtb_impact_case1.csv"))
    assert r.summary() == cli_text(at_root, "psd_example_vtb")


def test_frf_summary_is_the_cli_text(at_root):
    rec = modalkit.read("data/hammer_3dof.csv")
    r = quiet(modalkit.frf, rec, input="force")
    assert r.summary() == cli_text(at_root, "frf_example_hammer")


@pytest.mark.parametrize("how", ["paths", "recording", "frf"])
def test_modes_summary_is_the_cli_text(at_root, how):
    if how == "paths":
        r = quiet(modalkit.modes, "data/hammer_3dof.csv", input="force", output="all")
    elif how == "recording":
        r = quiet(modalkit.modes, modalkit.read("data/hammer_3dof.csv"), input="force", output="all")
    else:
        f = quiet(modalkit.frf, modalkit.read("data/hammer_3dof.csv"), input="force")
        r = quiet(modalkit.modes, f)
    assert r.summary() == cli_text(at_root, "modes_example_hammer")


def test_damping_summary_is_the_cli_text(at_root):
    r = quiet(modalkit.damping, modalkit.read("data/decay_sdof.csv"))
    assert r.summary() == cli_text(at_root, "damping_example_decay")


def test_check_autocorr_alias_summaries_are_the_cli_text(at_root):
    rec = modalkit.read("data/decay_sdof.csv")
    assert quiet(modalkit.check, rec, time_domain=True).summary() == cli_text(
        at_root, "check_example_decay"
    )
    assert quiet(modalkit.autocorr, rec).summary() == cli_text(
        at_root, "autocorr_example_decay"
    )
    assert modalkit.alias(120, 1000, bits=16, full_scale=10).summary() == cli_text(
        at_root, "alias_below_nyquist_bits"
    )


def test_summary_of_arrays_names_the_array_and_survives_pickling(at_root):
    rec = modalkit.read("data/vtb_impact_case1.csv")
    r = quiet(modalkit.psd, rec.data, rec.fs, names=rec.channels, units=rec.units)
    text = r.summary()
    want = cli_text(at_root, "psd_example_vtb")
    assert text.splitlines()[0] == "file       (array)"
    assert text.splitlines()[1:] == want.splitlines()[1:]
    assert pickle.loads(pickle.dumps(r)).summary() == text


def test_summary_names_python_arguments(at_root):
    # The check's findings name settings: as keyword arguments here, as flags on the CLI
    # ("remove it with linear detrending (--detrend linear)").
    rec = modalkit.read("data/vtb_impact_case1.csv")
    text = quiet(modalkit.check, rec).summary()
    assert "(`detrend` linear)" in text
    assert "--detrend" not in text
