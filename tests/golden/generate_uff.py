#!/usr/bin/env python3
"""Golden references for modalkit's UFF reader and writer, from pyuff.

Run with the pinned environment (CI never runs this; its outputs are committed):

    /work/venv/bin/python tests/golden/generate_uff.py

1. Reads the UFF files written by other software (tests/data/uff/pyuff_samples/*.uff and the
   real 4-channel 58b record) with pyuff and stores what pyuff read: every header field modalkit
   compares, and the data at a fixed set of indices plus count, sum and sum of squares.
2. Writes small UFF files with pyuff (tests/data/uff/written_by_pyuff/): dataset 58 time data
   and FRFs in ASCII and binary, single and double precision, real and complex, even and uneven
   abscissa, plus 15, 82, 55 (normal and complex modes), 151 and 164. The values pyuff was
   given and the values pyuff reads back are stored.
3. Reads the files modalkit wrote (tests/data/uff/written_by_modalkit/, made by the ignored
   test `regenerate_modalkit_written_files` in tests/uff.rs) with pyuff and records what it
   found, so a Rust test can compare without Python.

Writes tests/golden/uff.json. Float formatting: Python's repr (round-trips float64 exactly).
"""
import json
import pathlib

import numpy as np
import pyuff

assert np.__version__ == "2.3.5", np.__version__
assert pyuff.__version__ == "2.5.8", pyuff.__version__

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent
DATA = ROOT / "tests" / "data" / "uff"
SEED = 20261218
rng = np.random.default_rng(SEED)


def floats(a):
    return [float(v) for v in np.asarray(a, dtype=float).ravel()]


def sample_indices(n):
    """Indices compared for long records: the first and last 8, and 48 spread in between."""
    idx = set(range(min(n, 8))) | set(range(max(0, n - 8), n))
    idx |= set(int(i) for i in np.linspace(0, n - 1, 48).round()) if n > 0 else set()
    return sorted(idx)


def values_summary(data):
    data = np.asarray(data)
    idx = sample_indices(len(data))
    out = {"n": int(len(data)), "indices": idx}
    if np.iscomplexobj(data):
        out["re"] = floats(data.real[idx])
        out["im"] = floats(data.imag[idx])
        out["sum_re"] = float(np.sum(data.real))
        out["sum_im"] = float(np.sum(data.imag))
        out["sum_sq"] = float(np.sum(np.abs(data) ** 2))
    else:
        out["re"] = floats(data[idx])
        out["sum_re"] = float(np.sum(data))
        out["sum_sq"] = float(np.sum(data ** 2))
    return out


def describe(d):
    """The fields of one pyuff dataset dict that modalkit's tests compare."""
    t = int(d["type"])
    out = {"type": t}
    if t == 58:
        for k in ["id1", "id2", "id3", "id4", "id5", "rsp_ent_name", "ref_ent_name",
                  "ordinate_axis_units_lab", "abscissa_axis_units_lab", "orddenom_axis_units_lab"]:
            out[k] = str(d.get(k, "")).strip()
        for k in ["func_type", "rsp_node", "rsp_dir", "ref_node", "ref_dir", "ord_data_type",
                  "num_pts", "abscissa_spacing", "ordinate_spec_data_type", "binary"]:
            out[k] = int(d.get(k, 0))
        for k in ["abscissa_min", "abscissa_inc"]:
            out[k] = float(d.get(k, 0.0))
        out["x"] = values_summary(d["x"])
        out["data"] = values_summary(d["data"])
    elif t == 15:
        for k in ["node_nums", "def_cs", "disp_cs", "color", "x", "y", "z"]:
            out[k] = floats(d[k])
    elif t == 18:
        out["cs_num"] = floats(d["cs_num"])
        out["cs_type"] = floats(d["cs_type"])
        out["ref_cs_num"] = floats(d["ref_cs_num"])
        out["cs_name"] = [str(s) for s in d["cs_name"]]
        out["ref_o"] = floats(d["ref_o"])
        out["x_point"] = floats(d["x_point"])
        out["xz_point"] = floats(d["xz_point"])
    elif t == 82:
        out["trace_num"] = int(d["trace_num"])
        out["n_nodes"] = int(d["n_nodes"])
        out["id"] = str(d["id"]).strip()
        out["nodes"] = floats(d["nodes"])
    elif t == 55:
        for k in ["analysis_type", "data_type", "n_data_per_node", "mode_n"]:
            if k in d:
                out[k] = int(d[k])
        for k in ["freq", "modal_m", "modal_damp_vis"]:
            if k in d:
                out[k] = float(d[k])
        if "eig" in d:
            out["eig_re"] = float(np.real(d["eig"]))
            out["eig_im"] = float(np.imag(d["eig"]))
        out["node_nums"] = floats(d["node_nums"])
        for k in ["r1", "r2", "r3"]:
            v = np.asarray(d[k])
            out[k + "_re"] = floats(v.real)
            out[k + "_im"] = floats(v.imag) if np.iscomplexobj(v) else [0.0] * len(v)
    elif t == 151:
        for k in ["model_name", "description", "db_app", "program"]:
            out[k] = str(d[k]).strip()
    elif t == 164:
        out["units_code"] = int(d["units_code"])
        out["units_description"] = str(d["units_description"]).strip()
        for k in ["length", "force", "temp", "temp_offset"]:
            out[k] = float(d[k])
    return out


def read_all(path):
    u = pyuff.UFF(str(path))
    sets = u.read_sets()
    if isinstance(sets, dict):
        sets = [sets]
    return [describe(d) for d in sets]


golden = {"pyuff_version": pyuff.__version__, "read_by_pyuff": {}, "written_by_pyuff": {},
          "modalkit_read_by_pyuff": {}}

# 1. Files written by other software.
for p in sorted((DATA / "pyuff_samples").glob("*.uff")):
    golden["read_by_pyuff"][p.name] = read_all(p)
real = ROOT / "tests" / "data" / "real" / "pyuff_operational_4ch" / "operational_4ch.uff"
golden["read_by_pyuff"]["operational_4ch.uff"] = read_all(real)

# 2. Files written by pyuff.
out_dir = DATA / "written_by_pyuff"
out_dir.mkdir(parents=True, exist_ok=True)


def write(name, dsets, force_double=True):
    path = out_dir / name
    if path.exists():
        path.unlink()
    u = pyuff.UFF(str(path))
    u.write_sets(dsets, mode="add", force_double=force_double)
    written = []
    for d in dsets:
        w = {"type": int(d["type"])}
        if d["type"] == 58:
            w["x"] = floats(d["x"])
            data = np.asarray(d["data"])
            w["data_re"] = floats(data.real)
            w["data_im"] = floats(data.imag) if np.iscomplexobj(data) else []
        written.append(w)
    golden["written_by_pyuff"][name] = {"given": written, "read_back": read_all(path)}


N = 37  # not a multiple of any line length: short last lines everywhere
fs = 512.0
x_even = np.arange(N) / fs
time_data = rng.standard_normal(N) * 3.0
time_data[5] = 1.234567890123456e-7  # small and large magnitudes in one record
time_data[6] = -9.87654321e4


def f58(data, x, func_type, even, binary, ord_type, rsp_node=3, rsp_dir=3, ref_node=1, ref_dir=3,
        units="m/s^2", id1="acc point 3"):
    return pyuff.prepare_58(
        binary=binary, id1=id1, id2="NONE", id3="18-Dec-26 02:00:00", id4="NONE", id5="NONE",
        func_type=func_type, rsp_node=rsp_node, rsp_dir=rsp_dir, ref_node=ref_node, ref_dir=ref_dir,
        ord_data_type=ord_type, num_pts=len(data), abscissa_spacing=1 if even else 0,
        abscissa_min=float(x[0]), abscissa_inc=float(x[1] - x[0]) if even else 0.0,
        abscissa_spec_data_type=17 if func_type == 1 else 18,
        abscissa_axis_units_lab="s" if func_type == 1 else "Hz",
        ordinate_spec_data_type=12, ordinate_axis_units_lab=units,
        orddenom_spec_data_type=13 if func_type == 4 else 0,
        orddenom_axis_units_lab="N" if func_type == 4 else "NONE",
        data=data, x=x)


write("time_ascii_double.uff", [f58(time_data, x_even, 1, True, 0, 4)])
write("time_ascii_single.uff", [f58(time_data, x_even, 1, True, 0, 2)], force_double=False)
write("time_binary_double.uff", [f58(time_data, x_even, 1, True, 1, 4)])
x_uneven = np.cumsum(0.001 + 0.0005 * rng.random(N))
write("time_ascii_double_uneven.uff", [f58(time_data, x_uneven, 1, False, 0, 4)])
write("time_ascii_single_uneven.uff", [f58(time_data, x_uneven, 1, False, 0, 2)],
      force_double=False)

freq = np.arange(N) * 2.5
w = 2 * np.pi * freq
wn, zeta = 2 * np.pi * 40.0, 0.03
frf = -(w ** 2) / (wn ** 2 - w ** 2 + 2j * zeta * wn * w) / 1.7  # accelerance of an SDOF, 1.7 kg
coh = np.clip(0.9 + 0.1 * rng.random(N), 0, 1)
write("frf_ascii_double.uff", [f58(frf, freq, 4, True, 0, 6),
                               f58(coh, freq, 6, True, 0, 4, units="NONE", id1="coherence")])
write("frf_ascii_single.uff", [f58(frf, freq, 4, True, 0, 5)], force_double=False)
write("frf_binary_double.uff", [f58(frf, freq, 4, True, 1, 6)])
freq_uneven = np.cumsum(1.0 + rng.random(N))
write("frf_ascii_double_uneven.uff", [f58(frf, freq_uneven, 4, False, 0, 6)])
write("frf_ascii_single_uneven.uff", [f58(frf, freq_uneven, 4, False, 0, 5)], force_double=False)

nodes = pyuff.prepare_15(node_nums=[1, 2, 3, 4], def_cs=[0, 0, 0, 0], disp_cs=[0, 0, 0, 0],
                         color=[8, 8, 8, 8], x=[0.0, 0.1, 0.2, 0.3], y=[0.0, 0.0, 0.05, -0.05],
                         z=[0.0, 0.0, 0.0, 0.01])
line = pyuff.prepare_82(trace_num=1, n_nodes=5, color=8, id="outline", nodes=np.array([1, 2, 3, 0, 4]))
header = pyuff.prepare_151(model_name="golden model", description="pyuff-written geometry",
                           db_app="pyuff", date_db_created="18-Dec-26", time_db_created="02:00:00",
                           version_db1=0, version_db2=0, file_type=0,
                           date_db_saved="18-Dec-26", time_db_saved="02:00:00",
                           program="pyuff 2.5.8", date_db_written="18-Dec-26",
                           time_db_written="02:00:00")
units = pyuff.prepare_164(units_code=5, units_description="mm/N", temp_mode=2,
                          length=1000.0, force=1.0, temp=1.0, temp_offset=273.15)
mode1 = pyuff.prepare_55(model_type=1, analysis_type=2, data_ch=2, spec_data_type=8, data_type=2,
                         n_data_per_node=3, load_case=1, mode_n=1, freq=12.5, modal_m=0.75,
                         modal_damp_vis=0.02, modal_damp_his=0.0, node_nums=[1, 2, 3, 4],
                         r1=[0.0, 0.1, 0.2, 0.3], r2=[0.0, 0.0, 0.0, 0.0],
                         r3=[0.1, 0.5, -0.25, 1.0])
eig = complex(-0.02 * 2 * np.pi * 31.0, 2 * np.pi * 31.0 * np.sqrt(1 - 0.02 ** 2))
mode2 = pyuff.prepare_55(model_type=1, analysis_type=3, data_ch=2, spec_data_type=8, data_type=5,
                         n_data_per_node=3, load_case=1, mode_n=2, eig=eig, modal_a=0j, modal_b=0j,
                         node_nums=[1, 2, 3, 4],
                         r1=np.array([0.1, 0.2, 0.3, 0.4]) + 0.01j,
                         r2=np.zeros(4) + 0j, r3=np.array([1.0, -0.5, 0.25, 0.0]) - 0.05j)
write("geometry_modes.uff", [header, units, nodes, line, mode1, mode2])

# 3. Files modalkit wrote, read with pyuff.
mk = DATA / "written_by_modalkit"
for p in sorted(mk.glob("*.uff")):
    golden["modalkit_read_by_pyuff"][p.name] = read_all(p)

(HERE / "uff.json").write_text(json.dumps(golden, indent=1))
print("wrote", HERE / "uff.json")
