"""modalkit.report against the CLI's report.json (tests/snapshots/report_*.json, kept equal to
`modalkit report ... --json` by the Rust snapshot test), the folder it writes, and the
refusals that protect what is already there."""

import json
import warnings

import pytest

import modalkit
from test_cli import as_python, body, same, snapshot

EXAMPLE = ["data/hammer_3dof.csv", "data/decay_sdof.csv"]  # what `modalkit report` takes
VTB = "tests/data/real/vtb_analyzer_impact/case1_time.csv"


def quiet(f, *a, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", modalkit.ModalkitWarning)
        return f(*a, **kw)


@pytest.mark.parametrize(
    "case, paths", [("report_example", EXAMPLE), ("report_real_vtb_case1", [VTB])],
    ids=["report_example", "report_real_vtb_case1"],
)
def test_report_as_cli(root, tmp_path, monkeypatch, case, paths):
    # The snapshots name the inputs as given, relative to the repository root.
    monkeypatch.chdir(root)
    cli = snapshot(root, case)
    out = tmp_path / "report"
    r = quiet(modalkit.report, paths, out)
    # Warning texts: the CLI shows flags, Python its argument names.
    same(body(r.to_dict()), body(as_python(cli)))
    same(r.settings, cli["settings"])
    assert [i["path"] for i in r.input] == [i["path"] for i in cli["input"]]
    assert all(len(i["sha256"]) == 64 for i in r.input)
    assert [w["code"] for w in r.warnings] == [w["code"] for w in cli["warnings"]]
    # The folder holds the same document, the page, the summary and the plots.
    written = json.loads((out / "report.json").read_text())
    same(body(r.to_dict()), body(written))
    for name in ("report.html", "report.md", ".modalkit-report"):
        assert (out / name).is_file(), name
    assert r.out_dir == str(out)


def test_report_modes_are_the_readme_figures(root):
    # README: modes 19.233/43.297/61.240 Hz, zeta 0.01998/0.01500/0.01000, decay 12.500 Hz,
    # zeta 0.01200. Without out_dir nothing is written.
    r = quiet(modalkit.report, [root / p for p in EXAMPLE])
    assert r.out_dir is None
    modes = r.modes["modes"]
    assert [round(m["frequency_hz"], 3) for m in modes] == [19.233, 43.297, 61.240]
    assert [round(m["zeta_summary"], 5) for m in modes] == [0.01998, 0.01500, 0.01000]
    d = r.recordings[1]["damping"]
    assert round(d["natural_frequency_hz"], 3) == 12.5 and round(d["zeta"], 5) == 0.012


def test_report_refusals_leave_things_as_they_were(root, tmp_path):
    rec = str(root / "data" / "decay_sdof.csv")
    full = tmp_path / "full"
    full.mkdir()
    (full / "mine.txt").write_text("keep me")
    with pytest.raises(modalkit.OutputError) as e:
        modalkit.report([rec], full)
    assert "not empty" in str(e.value) and "`force`" in e.value.hint
    with pytest.raises(modalkit.OutputError) as e:
        modalkit.report([rec], full, force=True)
    assert "does not hold a previous modalkit report" in str(e.value)
    assert (full / "mine.txt").read_text() == "keep me" and len(list(full.iterdir())) == 1
    # A previous report is replaced with force, and only then.
    out = tmp_path / "r"
    quiet(modalkit.report, [rec], out)
    with pytest.raises(modalkit.OutputError):
        modalkit.report([rec], out)
    quiet(modalkit.report, [rec], out, force=True)
    # A folder that holds an input is never written into.
    inside = tmp_path / "data"
    inside.mkdir()
    copy = inside / "decay.csv"
    copy.write_bytes((root / "data" / "decay_sdof.csv").read_bytes())
    with pytest.raises(modalkit.InputError) as e:
        modalkit.report([copy], inside)
    assert "holds the input" in str(e.value)
    with pytest.raises(modalkit.InputError):
        modalkit.report([str(tmp_path / "missing.csv")], tmp_path / "x")
    assert not (tmp_path / "x").exists()
    with pytest.raises(modalkit.SettingError) as e:
        modalkit.report([rec], window="kaiser")
    assert "`window`" in str(e.value)
    with pytest.raises(modalkit.InputError):
        modalkit.report(42)
