#!/usr/bin/env python3
"""Combines the accuracy study's result files (accuracy_study --variant ...) into
   OUT/summary.md            the tables of docs/accuracy.md
   OUT/accuracy_points.json  [{quantity, configuration, cost_s, relative_error, noise, z}]: the
                             report's AccuracyPoint (pipeline/report/report_data.h), one per
                             steady variant and quantity
Every comparison is of steady-state values: the reference's steady window against each variant's
(the sample stage's rule), z = |x - x_ref| / sqrt(s^2 + s_ref^2), noise = sqrt(s^2 + s_ref^2) / |x_ref|
(the comparison's own relative error bar). Cost = flow CPU seconds to the stop (a steady result with
error(I) <= target I, or the cap). Usage: combine.py OUT_DIR"""
import json, math, pathlib, sys

QUANTITIES = ["I", "phi", "mu", "N1/P", "N2/P"]
# N1/P is ~0 on this scene, so a deviation relative to it means nothing: the ratios N1/P and N2/P
# (already normalised by P) are compared by their absolute deviation.
ABSOLUTE = {"N1/P", "N2/P"}
Z_WITHIN = 2.0  # "within its statistical error": |deviation| <= 2 combined standard errors


def load(out):
    runs = {}
    for f in sorted(pathlib.Path(out).glob("*.json")):
        if f.name.startswith(("scan-", "reference-bed", "accuracy_points", "reference-300")):
            continue
        d = json.loads(f.read_text())
        if "variant" in d:
            runs[d["variant"]] = d
    return runs


def compare(q, res, ref):
    a, b = res.get(q), ref.get(q)
    if not a or not b or a.get("value") is None or b.get("value") is None:
        return None
    sigma = math.hypot(a.get("error") or 0.0, b.get("error") or 0.0)
    d = abs(a["value"] - b["value"])
    scale = 1.0 if q in ABSOLUTE else abs(b["value"])
    return {"z": d / sigma if sigma > 0 else None,
            "rel": d / scale if scale > 0 else None,
            "noise": sigma / scale if scale > 0 else None}


def fmt(x, p=3):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    return f"{x:.{p}g}"


def steady(res):
    return res and res.get("verdict") == "steady" and res.get("rheology_valid")


def pareto(points):
    """Indices of the points no other beats on both cost and error (ties: one strictly)."""
    front = []
    for i, p in enumerate(points):
        if not any((o["cost_s"] <= p["cost_s"] and o["relative_error"] <= p["relative_error"]
                    and (o["cost_s"] < p["cost_s"] or o["relative_error"] < p["relative_error"]))
                   for o in points):
            front.append(i)
    return sorted(front, key=lambda i: points[i]["cost_s"])


def main():
    out = sys.argv[1]
    runs = load(out)
    ref = runs["reference"]
    rr = ref["result"]
    lines = ["| variant | verdict | stop t0 (target met) | flow cpu s | M p-steps/cpu-s | max δ/d | "
             "balance σyy / τyx | " + " | ".join(f"{q} (z)" for q in QUANTITIES) + " |",
             "|" + "---|" * (7 + len(QUANTITIES))]
    points = []
    entries = [(n, r, r.get("result"), r.get("flow_cpu_s")) for n, r in sorted(runs.items())]
    for w in ref.get("windows", []):
        entries.append((f"window-{w['window_length']:g}", dict(ref, variant="window"),
                        dict(w["steady_window"], verdict="steady", rheology_valid=True),
                        w["flow_cpu_s"]))
    for name, r, res, cpu in entries:
        if r.get("status") != "done":
            msg = r.get("message", "")[:110].replace("|", "/")
            lines.append(f"| {name} | {r.get('status')}: {msg} |" + " — |" * (5 + len(QUANTITIES)))
            continue
        stop = r.get("stop_time")
        met = r.get("reached_target")
        stop_cell = f"{fmt(stop)} ({'yes' if met else 'no'})" if met is not None else fmt(stop)
        if name.startswith("window-"):
            stop_cell = f"window {name[7:]} t0 from onset"
        blocks = res.get("block_count")
        verdict = res.get("verdict") + (f" ({blocks} blocks)" if blocks else "")
        head = (f"| {name} | {verdict} | {stop_cell} | {fmt(cpu)} | "
                f"{fmt((r.get('particle_steps_per_cpu_s') or 0) / 1e6)} | {fmt(r.get('max_overlap'), 2)} | "
                f"{fmt(res.get('balance_error_normal', r['result'].get('balance_error_normal')), 2)} / "
                f"{fmt(res.get('balance_error_shear', r['result'].get('balance_error_shear')), 2)} | ")
        if not steady(res):
            lines.append(head + " | ".join("not steady" for _ in QUANTITIES) + " |")
            continue
        cells = []
        for q in QUANTITIES:
            c = compare(q, res, rr)
            v = res[q]
            cells.append(f"{fmt(v['value'])} ± {fmt(v['error'], 2)} ({fmt(c and c['z'], 2)})")
            if c and c["rel"] is not None and cpu and name != "reference":
                points.append({"quantity": q, "configuration": name, "cost_s": cpu,
                               "relative_error": c["rel"], "noise": c["noise"], "z": c["z"]})
        lines.append(head + " | ".join(cells) + " |")

    lines += ["", "Pareto fronts (cost, deviation: relative for I, phi, mu, absolute for N1/P, N2/P), "
              "by increasing cost; * within error (z ≤ 2):", "",
              "| quantity | front | cheapest within error |", "|---|---|---|"]
    for q in QUANTITIES:
        pts = [p for p in points if p["quantity"] == q]
        front = ", ".join(f"{pts[i]['configuration']} ({fmt(pts[i]['cost_s'])} s, "
                          + (f"{pts[i]['relative_error']:.2g}" if q in ABSOLUTE
                             else f"{100 * pts[i]['relative_error']:.2g} %")
                          + f"{'*' if (pts[i]['z'] or 0) <= Z_WITHIN else ''})"
                          for i in pareto(pts))
        within = sorted((p for p in pts if p["z"] is not None and p["z"] <= Z_WITHIN),
                        key=lambda p: p["cost_s"])
        cheapest = f"{within[0]['configuration']} ({fmt(within[0]['cost_s'])} s)" if within else "—"
        lines.append(f"| {q} | {front} | {cheapest} |")
    pathlib.Path(out, "summary.md").write_text("\n".join(lines) + "\n")
    pathlib.Path(out, "accuracy_points.json").write_text(json.dumps(points, indent=1) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
