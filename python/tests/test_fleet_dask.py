"""The Dask fleet example on 2 local workers recovers the synthesized stiffness drift."""

import json
import subprocess
import sys

import pyarrow.parquet as pq


def test_fleet_example_recovers_the_drift(root, tmp_path):
    out = tmp_path / "fleet"
    script = root / "examples" / "python" / "fleet_dask.py"
    subprocess.run(
        [sys.executable, str(script), "--files", "24", "--workers", "2", "--out", str(out)],
        check=True, timeout=600,
    )
    summary = json.loads((out / "summary.json").read_text())
    assert summary["workers"] == 2 and summary["files"] == 24
    for key in ("f1_hz", "f2_hz"):
        d = summary["drift"][key]
        assert d["files_with_mode"] == 24
        # The frequency trend within 0.5 % of the truth, and the drift itself recovered.
        assert d["trend_max_error_percent"] < 0.5, d
        assert abs(d["recovered_drift_percent"] - d["true_drift_percent"]) < 0.5, d
    table = pq.read_table(out / "fleet.parquet")
    assert table.num_rows == 24
    assert {"hour", "status", "f1_hz", "zeta1", "band_5_20_hz_ms"} <= set(table.column_names)
    assert (out / "drift.svg").read_text().startswith("<svg")
