#!/usr/bin/env python3
"""Golden reference for the campaign's UFF export (modes.uff), read back in pyuff.

Run with the pinned environment after building modalkit (CI never runs this; its outputs are
committed):

    cargo build && /work/venv/bin/python tests/golden/generate_campaign_uff.py [path/to/modalkit]

1. Runs `modalkit campaign data/campaign/test.toml` (the example: a free-free beam, roving
   hammer) into a temporary folder and copies its modes.uff to tests/data/campaign/modes.uff.
2. Reads that file with pyuff and stores what pyuff found: the nodes of dataset 15 (ids,
   coordinate systems, coordinates), the trace lines of 82, and per dataset 55 the frequency,
   modal mass, damping and the three translations at every node.

Writes tests/golden/campaign_uff.json. tests/campaign.rs compares modalkit's own reading of the
committed file with it, and a fresh campaign run's report.json (shapes, geometry) with pyuff's
values. Float formatting: Python's repr (round-trips float64 exactly).
"""
import json
import pathlib
import shutil
import subprocess
import sys
import tempfile

import numpy as np
import pyuff

assert np.__version__ == "2.3.5", np.__version__
assert pyuff.__version__ == "2.5.8", pyuff.__version__

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent
BINARY = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "target" / "debug" / "modalkit"
COMMITTED = ROOT / "tests" / "data" / "campaign" / "modes.uff"


def floats(a):
    return [float(v) for v in np.asarray(a).ravel()]


def main():
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "out"
        subprocess.run(
            [str(BINARY), "campaign", str(ROOT / "data" / "campaign" / "test.toml"), "-o", str(out)],
            check=True,
            stdout=subprocess.DEVNULL,
        )
        COMMITTED.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(out / "modes.uff", COMMITTED)

    uff = pyuff.UFF(str(COMMITTED))
    sets = uff.read_sets()
    if isinstance(sets, dict):
        sets = [sets]
    types = [int(s["type"]) for s in sets]
    nodes = next(s for s in sets if s["type"] == 15)
    lines = [s for s in sets if s["type"] == 82]
    modes = [s for s in sets if s["type"] == 55]
    doc = {
        "generator": "tests/golden/generate_campaign_uff.py (pyuff 2.5.8, numpy 2.3.5)",
        "file": "tests/data/campaign/modes.uff",
        "dataset_types": types,
        "nodes": {
            "ids": [int(v) for v in nodes["node_nums"]],
            "def_cs": [int(v) for v in nodes["def_cs"]],
            "disp_cs": [int(v) for v in nodes["disp_cs"]],
            "x": floats(nodes["x"]),
            "y": floats(nodes["y"]),
            "z": floats(nodes["z"]),
        },
        "trace_lines": [[int(v) for v in l["nodes"]] for l in lines],
        "modes": [
            {
                "mode_n": int(m["mode_n"]),
                "frequency_hz": float(m["freq"]),
                "modal_mass": float(m["modal_m"]),
                "zeta": float(m["modal_damp_vis"]),
                "node_nums": [int(v) for v in m["node_nums"]],
                "r1": floats(np.real(m["r1"])),
                "r2": floats(np.real(m["r2"])),
                "r3": floats(np.real(m["r3"])),
            }
            for m in modes
        ],
    }
    path = HERE / "campaign_uff.json"
    path.write_text(json.dumps(doc, indent=1) + "\n")
    print(f"wrote {path} ({len(modes)} modes, {len(doc['nodes']['ids'])} nodes)")


if __name__ == "__main__":
    main()
