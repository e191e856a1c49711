"""A fleet of recordings on a Dask cluster: per file the sampling checks, PSD band levels
and the dominant modes, gathered into one Parquet table and a frequency-vs-time plot.

The example synthesizes its fleet: hourly impact responses of a two-mode structure whose
stiffness drifts (it loses 4 % over the campaign, so its frequencies fall by about 2 %),
with sensor noise and mains hum, written as CSV files. Each file is one Dask task that
reads it with modalkit and runs the analyses; the scheduler spreads the tasks over the
workers. Nothing here is specific to one machine: ``--scheduler tcp://host:8786`` runs the
same tasks on an existing cluster (the workers need ``pip install ./python`` and the files).

    python examples/python/fleet_dask.py --files 200 --workers 2 --out fleet/

prints the run time and the drift it recovered, and writes ``fleet/fleet.parquet``,
``fleet/drift.svg`` and ``fleet/summary.json``.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import time
import warnings

import numpy as np

FS = 1024.0  # S/s
DURATION_S = 4.0
F1_HZ, F2_HZ = 12.0, 31.0  # at the start of the campaign
ZETA = (0.012, 0.018)
STIFFNESS_LOSS = 0.04  # over the whole campaign
BANDS_HZ = [(5.0, 20.0), (20.0, 50.0), (50.0, 200.0)]


def true_frequency(f0: float, hour: float, hours: float) -> float:
    """f scales with sqrt(k): the frequency of the drifting structure at `hour`."""
    return f0 * np.sqrt(1.0 - STIFFNESS_LOSS * hour / hours)


def synthesize(directory: pathlib.Path, files: int, seed: int = 1) -> list[pathlib.Path]:
    """One impact response per hour: two decaying modes, noise and 50 Hz hum."""
    directory.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    t = np.arange(int(FS * DURATION_S)) / FS
    paths = []
    for hour in range(files):
        x = np.zeros_like(t)
        for f0, zeta, amp in ((F1_HZ, ZETA[0], 1.0), (F2_HZ, ZETA[1], 0.6)):
            fn = true_frequency(f0, hour, files)
            wn = 2 * np.pi * fn
            wd = wn * np.sqrt(1 - zeta**2)
            x += amp * rng.uniform(0.8, 1.2) * np.exp(-zeta * wn * t) * np.sin(wd * t)
        x += 0.002 * rng.standard_normal(t.size) + 0.001 * np.sin(2 * np.pi * 50 * t)
        path = directory / f"sensor01_h{hour:04d}.csv"
        with open(path, "w") as fh:
            fh.write(f"# hour: {hour}\nt,acc[m/s^2]\n")
            np.savetxt(fh, np.column_stack([t, x]), delimiter=",", fmt="%.9g")
        paths.append(path)
    return paths


def analyse(path: str) -> dict:
    """One file: checks, PSD band levels, the dominant modes (one Dask task)."""
    import modalkit

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rec = modalkit.read(path)
        check = modalkit.check(rec, max_freq=100.0, time_domain=True)
        psd = modalkit.psd(rec, nperseg=1024)
        modes = modalkit.damping(rec, all_modes=True, start=0.0).modes
    hour = int(dict(rec.metadata).get("hour", -1))
    row = {
        "file": pathlib.Path(path).name,
        "hour": hour,
        "status": check.status,
        "findings": ",".join(sorted({f["code"] for f in check.findings})),
        "warnings": ",".join(sorted({getattr(w.message, "code", "other") for w in caught})),
        "rms": float(psd.channels[0]["rms"]),
    }
    for lo, hi in BANDS_HZ:
        band = (psd.frequency_hz >= lo) & (psd.frequency_hz < hi)
        row[f"band_{lo:g}_{hi:g}_hz_ms"] = float(np.sum(psd.psd[band]) * psd.df_hz)
    # The two strongest modes, by frequency.
    def level_db(m):
        seen = [s["level_db"] for s in m["modes_seen"] if s["frequency_hz"] == m["analysed_mode_hz"]]
        return seen[0] if seen else -np.inf

    strongest = sorted(modes, key=level_db, reverse=True)
    found = sorted(strongest[:2], key=lambda m: m["natural_frequency_hz"])
    for i in range(2):
        m = found[i] if i < len(found) else None
        row[f"f{i + 1}_hz"] = float(m["natural_frequency_hz"]) if m else float("nan")
        row[f"zeta{i + 1}"] = float(m["zeta"]) if m else float("nan")
    return row


def write_parquet(rows: list[dict], path: pathlib.Path) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    columns = {k: [r[k] for r in rows] for k in rows[0]}
    pq.write_table(pa.table(columns), path)


def write_plot(rows: list[dict], hours: int, path: pathlib.Path) -> None:
    """Frequency of each mode against time, with the truth: a plain SVG (no plotting
    library needed on the machine that gathers)."""
    w, h, m = 800, 520, 60
    panels = [("f1_hz", F1_HZ), ("f2_hz", F2_HZ)]
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
             f'<rect width="{w}" height="{h}" fill="white"/>',
             f'<text x="{w / 2}" y="20" text-anchor="middle" font-size="15">Dominant modes against time (the stiffness drifts -{100 * STIFFNESS_LOSS:g} %)</text>']
    ph = (h - 2 * m) / 2
    for p, (key, f0) in enumerate(panels):
        top = m + p * ph
        ys = [r[key] for r in rows if np.isfinite(r[key])]
        truth = [true_frequency(f0, hr, hours) for hr in range(hours)]
        lo, hi = min(ys + truth), max(ys + truth)
        pad = 0.1 * (hi - lo or 1.0)
        lo, hi = lo - pad, hi + pad

        def X(hr):
            return m + (w - 2 * m) * hr / max(hours - 1, 1)

        def Y(f):
            return top + ph - 20 - (ph - 40) * (f - lo) / (hi - lo)

        parts.append(f'<rect x="{m}" y="{top + 20}" width="{w - 2 * m}" height="{ph - 40}" fill="none" stroke="#888"/>')
        parts.append(f'<text x="{m - 8}" y="{Y(hi - pad):.1f}" text-anchor="end">{hi - pad:.2f}</text>')
        parts.append(f'<text x="{m - 8}" y="{Y(lo + pad):.1f}" text-anchor="end">{lo + pad:.2f}</text>')
        parts.append(f'<text x="{m + 4}" y="{top + 34}">mode {p + 1}, Hz</text>')
        line = " ".join(f"{X(hr):.1f},{Y(f):.1f}" for hr, f in enumerate(truth))
        parts.append(f'<polyline points="{line}" fill="none" stroke="#d62728" stroke-width="1.5"/>')
        for r in rows:
            if np.isfinite(r[key]):
                parts.append(f'<circle cx="{X(r["hour"]):.1f}" cy="{Y(r[key]):.1f}" r="2" fill="#1f77b4"/>')
    parts.append(f'<text x="{w / 2}" y="{h - 15}" text-anchor="middle">hour (one recording each; dots: modalkit, line: truth)</text>')
    parts.append("</svg>")
    path.write_text("\n".join(parts))


def drift_summary(rows: list[dict], hours: int) -> dict:
    """The recovered trend: a straight line through each mode's frequencies, compared with
    the true frequency over the campaign."""
    out = {}
    hr = np.array([r["hour"] for r in rows], dtype=float)
    for key, f0 in (("f1_hz", F1_HZ), ("f2_hz", F2_HZ)):
        f = np.array([r[key] for r in rows])
        ok = np.isfinite(f)
        slope, icpt = np.polyfit(hr[ok], f[ok], 1)
        truth = np.array([true_frequency(f0, h, hours) for h in hr])
        trend = slope * hr + icpt
        out[key] = {
            "files_with_mode": int(ok.sum()),
            "true_drift_percent": 100 * (truth[-1] / truth[0] - 1) if len(truth) > 1 else 0.0,
            "recovered_drift_percent": 100 * (trend[-1] / trend[0] - 1) if len(trend) > 1 else 0.0,
            "trend_max_error_percent": float(np.max(np.abs(trend / truth - 1)) * 100),
            "file_max_error_percent": float(np.nanmax(np.abs(f / truth - 1)) * 100),
        }
    return out


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--files", type=int, default=200, help="recordings to synthesize (one per hour)")
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster workers (processes)")
    ap.add_argument("--scheduler", help="address of an existing Dask scheduler (tcp://host:8786)")
    ap.add_argument("--out", type=pathlib.Path, default=pathlib.Path("fleet"))
    args = ap.parse_args(argv)

    from dask.distributed import Client, LocalCluster

    paths = synthesize(args.out / "recordings", args.files)
    if args.scheduler:
        client, cluster = Client(args.scheduler), None
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        start = time.perf_counter()
        futures = client.map(analyse, [str(p) for p in paths])
        rows = sorted(client.gather(futures), key=lambda r: r["hour"])
        seconds = time.perf_counter() - start
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    write_parquet(rows, args.out / "fleet.parquet")
    write_plot(rows, args.files, args.out / "drift.svg")
    summary = {
        "files": args.files,
        "workers": args.workers if not args.scheduler else None,
        "scheduler": args.scheduler or "LocalCluster",
        "analysis_seconds": seconds,
        "drift": drift_summary(rows, args.files),
    }
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(json.dumps(summary, indent=2))
    return summary


if __name__ == "__main__":
    main()
