#!/usr/bin/env python3
"""Writes the rapid-regime table (issue #20) from a catalog: one object per sampled run.

Usage: bench/rapid/collect.py CATALOG [--out bench/rapid/results.json] [--markdown]

Per run, with the catalog's names: theta_deg, layer_height, status, I, phi, mu, n1_over_p,
n2_over_p and their _err (steady runs only), t95, the dominant frequencies of y_com, h_bulk and
KE with their resolution and verdict, delta_h_bulk (max - min of the per-frame bulk height over
the analysed window) and h_bulk_rms_peak_to_peak (2 sqrt(2) times its standard deviation: the
peak-to-peak of a sine of that rms), and the flow's cost: simulated time, wall time, threads,
particle-steps per second. Standard library only; opens the catalog read-only.
"""
import argparse
import json
import math
import sqlite3
import statistics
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
        row = db.execute("SELECT * FROM runs WHERE key_hash = ? AND stage = 'flow'",
                         (key,)).fetchone()
        if row is not None:
            return row
    return None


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
        row.update(flow_cost(db, flow_of(db, run)))
        rows.append(row)
    return rows


def fmt(value, err=None, digits=3):
    if value is None:
        return "—"
    text = f"{value:.{digits}g}"
    return text if err is None else f"{text} ± {err:.2g}"


def markdown(rows):
    head = ("| θ (°) | status | I | φ | μ | N1/P | N2/P | T95 | f(y_com) | f(h_bulk) | f(KE) "
            "| Δh_bulk | t simulated | wall (s) |")
    lines = [head, "|" + "|".join(["---"] * (head.count("|") - 1)) + "|"]
    for r in rows:
        def freq(name):
            if r.get(f"f_{name}") is None:
                return "—"
            mark = "" if r.get(f"f_{name}_verdict") == "oscillating" else " (no peak)"
            return f"{r[f'f_{name}']:.3f} ± {r[f'f_{name}_resolution']:.3f}{mark}"
        lines.append("| " + " | ".join([
            fmt(r["theta_deg"]), r["status"], fmt(r["I"], r["I_err"]),
            fmt(r["phi"], r["phi_err"]), fmt(r["mu"], r["mu_err"]),
            fmt(r["n1_over_p"], r["n1_over_p_err"]), fmt(r["n2_over_p"], r["n2_over_p_err"]),
            fmt(r["t95"]), freq("y_com"), freq("h_bulk"), freq("ke"),
            fmt(r.get("delta_h_bulk")), fmt(r.get("simulated_time"), digits=4),
            fmt(r.get("wall_time_s"), digits=4)]) + " |")
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("catalog")
    parser.add_argument("--out", default=None, help="write the JSON there (default: stdout)")
    parser.add_argument("--markdown", action="store_true", help="print a Markdown table too")
    args = parser.parse_args()
    try:
        rows = collect(args.catalog)
    except sqlite3.Error as error:
        sys.exit(f"{args.catalog}: {error}")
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
