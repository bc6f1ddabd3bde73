#!/usr/bin/env python3
"""Writes the rapid-regime table (issue #20) from a catalog: one object per sampled run.

Usage: bench/rapid/collect.py CATALOG [CATALOG ...] [--out bench/rapid/results.json] [--markdown]

Per run, with the catalog's names: theta_deg, layer_height, status, I, phi, mu, n1_over_p,
n2_over_p and their _err (steady runs only), t95, the dominant frequencies of y_com, h_bulk and
KE with their resolution and verdict, delta_h_bulk (max - min of the per-frame bulk height over
the analysed window) and h_bulk_rms_peak_to_peak (2 sqrt(2) times its standard deviation: the
peak-to-peak of a sine of that rms), and the flow's cost: simulated time, wall time, threads,
particle-steps per second. Flows not yet sampled (running, interrupted, or stopped short of
their sample) are listed from their last checkpoint, with status "in progress": the simulated
time reached, the kinetic energy per grain over the last 100 t0 and its trend per t0 over the
last 200 t0. Standard library only; opens the catalog read-only.
"""
import argparse
import json
import math
import os
import sqlite3
import statistics
import struct
import sys

BULK = ["theta_deg", "layer_height", "status", "I", "I_err", "phi", "phi_err", "mu", "mu_err",
        "n1_over_p", "n1_over_p_err", "n2_over_p", "n2_over_p_err", "box_x", "box_z",
        "particle_count"]


def connect(path):
    connection = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    connection.row_factory = sqlite3.Row
    return connection


def flow_of(db, sample_run):
    """The flow execution whose key hash the sample lists among its inputs."""
    inputs = json.loads(db.execute("SELECT inputs FROM runs WHERE run_id = ?",
                                   (sample_run,)).fetchone()["inputs"] or "[]")
    for key in inputs:
        # A flow interrupted and resumed has several executions under one key: the finished one.
        row = db.execute("SELECT * FROM runs WHERE key_hash = ? AND stage = 'flow' "
                         "ORDER BY status = 'done' DESC, run_id DESC", (key,)).fetchone()
        if row is not None:
            return row
    return None


def scene_of(db, run_id, depth=0):
    """The scene (base layout, friction, E in Pa, rolling friction) of a run, found through its
    inputs' key hashes (sample -> flow -> settle, which names the scene)."""
    run = db.execute("SELECT scene_hash, inputs FROM runs WHERE run_id = ?", (run_id,)).fetchone()
    if run is None or depth > 4:
        return {}
    if run["scene_hash"]:
        scene = db.execute("SELECT scene FROM scenes WHERE scene_hash = ?",
                           (run["scene_hash"],)).fetchone()
        if scene is None:
            return {}
        config = json.loads(scene["scene"])
        contact = config.get("contact", {})
        reference = config.get("reference", {})
        # E is stored in m g / d^2 (docs/units.md), m the mass of a grain of diameter d.
        stress_unit = (reference.get("density_kg_m3", 2500.0) * math.pi / 6.0 *
                       reference.get("gravity_m_s2", 9.81) * reference.get("diameter_m", 1e-3))
        return {"base_layout": config.get("base", {}).get("layout"),
                "friction": contact.get("friction"),
                "rolling_friction": contact.get("rolling_friction"),
                "young_modulus_pa": contact.get("young_modulus", math.nan) * stress_unit}
    for key in json.loads(run["inputs"] or "[]"):
        upstream = db.execute("SELECT run_id FROM runs WHERE key_hash = ?", (key,)).fetchone()
        if upstream is not None:
            return scene_of(db, upstream["run_id"], depth + 1)
    return {}


def flow_cost(db, flow):
    if flow is None:
        return {}
    last = db.execute("SELECT max(t) AS t FROM (SELECT value AS t FROM time_series "
                      "WHERE run_id = ? AND quantity = 't')", (flow["run_id"],)).fetchone()
    return {"flow_run_id": flow["run_id"], "simulated_time": last["t"],
            "wall_time_s": flow["wall_time"], "threads": flow["threads"],
            "particle_steps_per_second": flow["particle_steps_per_second"]}


def spectra(db, run):
    out = {}
    for row in db.execute("SELECT signal, dominant_frequency, resolution, verdict FROM spectra "
                          "WHERE run_id = ?", (run,)):
        name = {"ke": "ke"}.get(row["signal"], row["signal"])
        out[f"f_{name}"] = row["dominant_frequency"]
        out[f"f_{name}_resolution"] = row["resolution"]
        out[f"f_{name}_verdict"] = row["verdict"]
    return out


def h_bulk_swing(db, run):
    values = [r["value"] for r in db.execute(
        "SELECT value FROM time_series WHERE run_id = ? AND series = 'sample' AND "
        "quantity = 'h_bulk' ORDER BY i", (run,)) if r["value"] is not None]
    if len(values) < 2:
        return {}
    return {"delta_h_bulk": max(values) - min(values),
            "h_bulk_rms_peak_to_peak": 2.0 * math.sqrt(2.0) * statistics.pstdev(values)}


def scalar(db, run, name):
    row = db.execute("SELECT value FROM scalars WHERE run_id = ? AND name = ?",
                     (run, name)).fetchone()
    return None if row is None else row["value"]


def cbor(data, i=0):
    """The item at data[i:] of a CBOR document (RFC 8949, the subset nlohmann::json writes)."""
    head = data[i]
    major, info = head >> 5, head & 31
    i += 1
    if major == 7:
        if info == 25:
            raise ValueError("half-precision float")
        if info in (26, 27):
            size = 4 if info == 26 else 8
            return struct.unpack(">f" if size == 4 else ">d", data[i:i + size])[0], i + size
        return {20: False, 21: True, 22: None}[info], i
    if info >= 24:
        size = 1 << (info - 24)
        value, i = int.from_bytes(data[i:i + size], "big"), i + size
    else:
        value = info
    if major == 0:
        return value, i
    if major == 1:
        return -1 - value, i
    if major in (2, 3):
        chunk = data[i:i + value]
        return (chunk if major == 2 else chunk.decode()), i + value
    if major == 4:
        items = []
        for _ in range(value):
            item, i = cbor(data, i)
            items.append(item)
        return items, i
    if major == 5:
        items = {}
        for _ in range(value):
            key, i = cbor(data, i)
            items[key], i = cbor(data, i)
        return items, i
    return cbor(data, i)  # a tag: its item


def trend(times, values):
    """Least-squares slope of values against times."""
    mean_t, mean_v = statistics.fmean(times), statistics.fmean(values)
    var = sum((t - mean_t) ** 2 for t in times)
    return sum((t - mean_t) * (v - mean_v) for t, v in zip(times, values)) / var if var else None


def in_progress(db, path, sampled_keys):
    """Flows without a sample, from their last checkpoint's time series (one per key: the
    latest execution)."""
    rows = []
    latest = {}
    for flow in db.execute("SELECT run_id, key_hash, status, config FROM runs "
                           "WHERE stage = 'flow' ORDER BY run_id").fetchall():
        latest[flow["key_hash"]] = flow
    for key, flow in latest.items():
        if key in sampled_keys:
            continue
        last = db.execute("SELECT time, store_path FROM checkpoints WHERE run_id = ? "
                          "ORDER BY time DESC LIMIT 1", (flow["run_id"],)).fetchone()
        if last is None:
            continue
        with open(os.path.join(path + ".store", last["store_path"]), "rb") as handle:
            samples = cbor(handle.read())[0]["samples"]
        # Each row: t, KE translational, KE rotational, KE, y_com, surface height, N, max overlap.
        t_end = samples[-1][0]
        recent = [r for r in samples if r[0] >= t_end - 100.0]
        slope_rows = [r for r in samples if r[0] >= t_end - 200.0]
        config = json.loads(flow["config"] or "{}")
        flow_config = config.get("flow", config)
        rows.append({
            "flow_run_id": flow["run_id"], "status": "in progress",
            "execution_status": flow["status"],
            "theta_deg": flow_config.get("theta_deg"),
            "simulated_time": t_end,
            "ke_last_100": statistics.fmean(r[3] for r in recent),
            "ke_trend_per_t0": trend([r[0] for r in slope_rows], [r[3] for r in slope_rows]),
            "y_com_last_100": statistics.fmean(r[4] for r in recent),
            "max_overlap": max(r[7] for r in samples),
            **scene_of(db, flow["run_id"])})
    return rows


def collect(path):
    db = connect(path)
    rows = []
    for bulk in db.execute("SELECT run_id, " + ", ".join(BULK) + " FROM bulk ORDER BY "
                           "particle_count, theta_deg").fetchall():
        run = bulk["run_id"]
        row = {"sample_run_id": run}
        row.update({k: bulk[k] for k in BULK})
        row["t95"] = scalar(db, run, "t95")
        row["steady_kinetic_energy"] = scalar(db, run, "steady_kinetic_energy")
        row.update(spectra(db, run))
        row.update(h_bulk_swing(db, run))
        flow = flow_of(db, run)
        row["flow_key_hash"] = flow["key_hash"] if flow is not None else None
        row.update(flow_cost(db, flow))
        row.update(scene_of(db, run))
        rows.append(row)
    sampled = {r["flow_key_hash"] for r in rows if r.get("flow_key_hash")}
    return rows + in_progress(db, path, sampled)


def fmt(value, err=None, digits=3):
    if value is None:
        return "—"
    text = f"{value:.{digits}g}"
    return text if err is None else f"{text} ± {err:.2g}"


def scene_label(row):
    if row.get("base_layout") is None:
        return "—"
    label = f"{row['base_layout']}, μ {row['friction']:g}"
    if row.get("rolling_friction"):
        label += f", μ_r {row['rolling_friction']:g}"
    return label + f", E {row['young_modulus_pa']:.2g} Pa"


def markdown(rows):
    head = ("| θ (°) | scene | status | I | φ | μ | N1/P | N2/P | T95 | f(y_com) | f(h_bulk) | f(KE) "
            "| Δh_bulk | t simulated | wall (s) |")
    lines = [head, "|" + "|".join(["---"] * (head.count("|") - 1)) + "|"]
    for r in rows:
        if r["status"] == "in progress":
            lines.append(f"| {fmt(r['theta_deg'])} | {scene_label(r)} | in progress: "
                         f"t = {r['simulated_time']:.0f}, "
                         f"KE {r['ke_last_100']:.0f} m g d, {r['ke_trend_per_t0']:+.2f} per t0 "
                         "|" + " |" * (head.count("|") - 3))
            continue

        def freq(name):
            if r.get(f"f_{name}") is None:
                return "—"
            mark = "" if r.get(f"f_{name}_verdict") == "oscillating" else " (no peak)"
            return f"{r[f'f_{name}']:.3f} ± {r[f'f_{name}_resolution']:.3f}{mark}"
        lines.append("| " + " | ".join([
            fmt(r["theta_deg"]), scene_label(r), r["status"], fmt(r["I"], r["I_err"]),
            fmt(r["phi"], r["phi_err"]), fmt(r["mu"], r["mu_err"]),
            fmt(r["n1_over_p"], r["n1_over_p_err"]), fmt(r["n2_over_p"], r["n2_over_p_err"]),
            fmt(r["t95"]), freq("y_com"), freq("h_bulk"), freq("ke"),
            fmt(r.get("delta_h_bulk")), fmt(r.get("simulated_time"), digits=4),
            fmt(r.get("wall_time_s"), digits=4)]) + " |")
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("catalogs", nargs="+", metavar="catalog")
    parser.add_argument("--out", default=None, help="write the JSON there (default: stdout)")
    parser.add_argument("--markdown", action="store_true", help="print a Markdown table too")
    args = parser.parse_args()
    rows = []
    for catalog in args.catalogs:
        try:
            rows += [dict(row, catalog=os.path.basename(catalog)) for row in collect(catalog)]
        except (sqlite3.Error, OSError) as error:
            sys.exit(f"{catalog}: {error}")
    text = json.dumps(rows, indent=1)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as out:
            out.write(text + "\n")
    else:
        print(text)
    if args.markdown:
        print(markdown(rows), file=sys.stderr if not args.out else sys.stdout)


if __name__ == "__main__":
    main()
