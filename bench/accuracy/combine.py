#!/usr/bin/env python3
"""Combines the accuracy study's result files (accuracy_study --variant V [--seed S]) into
   OUT/summary.md            the tables of docs/accuracy.md
   OUT/accuracy_points.json  [{quantity, configuration, cost_s, relative_error, noise, z}]: the
                             report's AccuracyPoint (pipeline/report/report_data.h), one per
                             variant (all its realisations together) and quantity
Every comparison is of steady-state values (the sample stage's rule). A variant run on several
beds (--seed: V, V-s2, V-s3) is one estimate: the mean x of its steady realisations with the error
  s = max(sqrt(sum s_i^2) / n, std(x_i) / sqrt(n))   (n >= 2; s_1 for one realisation),
i.e. the block errors, or the realisation spread where that is larger (on this scene it often
is). The reference is the mean of the reference's realisations in the same way.
z = |x - x_ref| / sqrt(s^2 + s_ref^2), noise = sqrt(s^2 + s_ref^2) / |x_ref| (relative; absolute
for N1/P, N2/P). Cost = the mean flow CPU seconds of the variant's realisations to their stop (a
steady result with error(I) <= target I, or the cap), steady or not. Usage: combine.py OUT_DIR"""
import json, math, pathlib, statistics, sys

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


def group_name(run):
    return run.get("base_variant", run["variant"])


def fmt(x, p=3):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    return f"{x:.{p}g}"


def steady(res):
    return bool(res) and res.get("verdict") == "steady" and bool(res.get("rheology_valid"))


def estimate(results, q):
    """{value, error, n, spread} of quantity q over steady results (each {value, error})."""
    pairs = [(r[q]["value"], r[q].get("error") or 0.0) for r in results
             if r.get(q) and r[q].get("value") is not None]
    if not pairs:
        return None
    n = len(pairs)
    values = [v for v, _ in pairs]
    mean = sum(values) / n
    block = math.sqrt(sum(e * e for _, e in pairs)) / n
    spread = statistics.stdev(values) if n >= 2 else None
    error = max(block, spread / math.sqrt(n)) if spread is not None else block
    return {"value": mean, "error": error, "n": n, "spread": spread}


def compare(q, a, b):
    if not a or not b:
        return None
    sigma = math.hypot(a["error"], b["error"])
    d = abs(a["value"] - b["value"])
    scale = 1.0 if q in ABSOLUTE else abs(b["value"])
    return {"z": d / sigma if sigma > 0 else None,
            "rel": d / scale if scale > 0 else None,
            "noise": sigma / scale if scale > 0 else None}


def pareto(points):
    """Indices of the points no other beats on both cost and error (ties: one strictly)."""
    front = []
    for i, p in enumerate(points):
        if not any((o["cost_s"] <= p["cost_s"] and o["relative_error"] <= p["relative_error"]
                    and (o["cost_s"] < p["cost_s"] or o["relative_error"] < p["relative_error"]))
                   for o in points):
            front.append(i)
    return sorted(front, key=lambda i: points[i]["cost_s"])


def dev_text(q, rel):
    return f"{rel:.2g}" if q in ABSOLUTE else f"{100 * rel:.2g} %"


def run_table(runs, ref):
    lines = ["| run | seed | verdict | stop t0 (target met) | flow cpu s | M p-steps/cpu-s | max δ/d | "
             "balance σyy / τyx | " + " | ".join(f"{q} (z)" for q in QUANTITIES) + " |",
             "|" + "---|" * (8 + len(QUANTITIES))]
    entries = [(n, r, r.get("result"), r.get("flow_cpu_s")) for n, r in sorted(runs.items())]
    first = runs["reference"]
    for w in first.get("windows", []):
        entries.append((f"window-{w['window_length']:g}", dict(first, variant="window"),
                        dict(w["steady_window"], verdict="steady", rheology_valid=True),
                        w["flow_cpu_s"]))
    for name, r, res, cpu in entries:
        seed = r.get("seed", r.get("scene", {}).get("seed", ""))
        if r.get("status") != "done":
            msg = r.get("message", "")[:110].replace("|", "/")
            lines.append(f"| {name} | {seed} | {r.get('status')}: {msg} |"
                         + " — |" * (5 + len(QUANTITIES)))
            continue
        stop = r.get("stop_time")
        met = r.get("reached_target")
        stop_cell = f"{fmt(stop)} ({'yes' if met else 'no'})" if met is not None else fmt(stop)
        if name.startswith("window-"):
            stop_cell = f"window {name[7:]} t0 from onset"
        blocks = res.get("block_count")
        verdict = res.get("verdict") + (f" ({blocks} blocks)" if blocks else "")
        head = (f"| {name} | {seed} | {verdict} | {stop_cell} | {fmt(cpu)} | "
                f"{fmt((r.get('particle_steps_per_cpu_s') or 0) / 1e6)} | {fmt(r.get('max_overlap'), 2)} | "
                f"{fmt(res.get('balance_error_normal', r['result'].get('balance_error_normal')), 2)} / "
                f"{fmt(res.get('balance_error_shear', r['result'].get('balance_error_shear')), 2)} | ")
        if not steady(res):
            lines.append(head + " | ".join("not steady" for _ in QUANTITIES) + " |")
            continue
        cells = []
        for q in QUANTITIES:
            v = res[q]
            c = compare(q, {"value": v["value"], "error": v["error"] or 0.0}, ref.get(q))
            cells.append(f"{fmt(v['value'])} ± {fmt(v['error'], 2)} ({fmt(c and c['z'], 2)})")
        lines.append(head + " | ".join(cells) + " |")
    return lines, entries


def base_spacing(box, diameter=2.0):
    """The square base's sphere spacing on a box of this size (dem/base.cpp: round(box / d_b)
    spheres per side, spread evenly)."""
    return box / max(1, round(box / diameter))


def base_size_table(groups, estimates):
    """The base-size axis against the largest base: the reference is the 6d base."""
    by_name = {e["name"]: e for e in estimates}
    sizes = []
    for g, members in groups.items():
        if g == "reference" or members[0].get("axis") == "box":
            box = members[0]["scene"]["box_x"]
            sizes.append((box, g))
    if len(sizes) < 2:
        return []
    sizes.sort()
    largest = by_name[sizes[-1][1]]["values"]
    lines = ["", f"Base size at h ≈ 10d against the largest base ({sizes[-1][0]:g}d); cost per t0 = "
             "mean flow CPU s / mean stop time:", "",
             "| base | spacing of the 2d base spheres | particles | steady / runs | CPU s per t0 | "
             + " | ".join(f"{q} (z vs largest)" for q in QUANTITIES) + " |",
             "|" + "---|" * (5 + len(QUANTITIES))]
    for box, g in sizes:
        e = by_name[g]
        done = [r for r in groups[g] if r.get("status") == "done"]
        per_t0 = (sum(r["flow_cpu_s"] for r in done) / sum(r["stop_time"] for r in done)
                  if done else None)
        cells = []
        for q in QUANTITIES:
            v = e["values"][q]
            c = compare(q, v, largest[q]) if g != sizes[-1][1] else None
            cells.append("not steady" if v is None else
                         f"{fmt(v['value'])} ± {fmt(v['error'], 2)} ({fmt(c and c['z'], 2)})")
        lines.append(f"| {box:g}d | {base_spacing(box):.4g}d | {groups[g][0]['scene']['particle_count']} | "
                     f"{e['steady']} / {e['runs']} | {fmt(per_t0)} | " + " | ".join(cells) + " |")
    return lines


def main():
    out = sys.argv[1]
    runs = load(out)
    groups = {}
    for name, r in runs.items():
        groups.setdefault(group_name(r), []).append(r)
    ref_results = [r["result"] for r in groups["reference"]
                   if r.get("status") == "done" and steady(r["result"])]
    ref = {q: estimate(ref_results, q) for q in QUANTITIES}

    lines, entries = run_table(runs, ref)

    # One estimate per variant: its realisations together; the windows of the first reference.
    estimates = []
    for g, members in sorted(groups.items()):
        done = [r for r in members if r.get("status") == "done"]
        cpus = [r["flow_cpu_s"] for r in done]
        results = [r["result"] for r in done if steady(r["result"])]
        estimates.append({"name": g, "runs": len(members), "steady": len(results),
                          "cost": sum(cpus) / len(cpus) if cpus else None,
                          "values": {q: estimate(results, q) for q in QUANTITIES}})
    for name, r, res, cpu in entries:
        if name.startswith("window-"):
            estimates.append({"name": name, "runs": 1, "steady": 1, "cost": cpu,
                              "values": {q: estimate([res], q) for q in QUANTITIES}})

    lines += ["", "Per variant (all its realisations; mean ± error as in combine.py's header; "
              "z against the reference's realisations):", "",
              "| variant | steady / runs | mean flow cpu s | " + " | ".join(f"{q} (z)" for q in QUANTITIES)
              + " |", "|" + "---|" * (3 + len(QUANTITIES))]
    points = []
    for e in estimates:
        label = e["name"] + (f" ({e['steady']}/{e['runs']} seeds)" if e["runs"] > 1 else "")
        cells = []
        for q in QUANTITIES:
            v = e["values"][q]
            c = compare(q, v, ref[q])
            if v is None:
                cells.append("not steady")
                continue
            cells.append(f"{fmt(v['value'])} ± {fmt(v['error'], 2)} ({fmt(c and c['z'], 2)})")
            if c and c["rel"] is not None and e["cost"] and e["name"] != "reference":
                points.append({"quantity": q, "configuration": label, "cost_s": e["cost"],
                               "relative_error": c["rel"], "noise": c["noise"], "z": c["z"]})
        lines.append(f"| {e['name']} | {e['steady']} / {e['runs']} | {fmt(e['cost'])} | "
                     + " | ".join(cells) + " |")

    lines += base_size_table(groups, estimates)

    lines += ["", "Pareto fronts (cost, deviation: relative for I, phi, mu, absolute for N1/P, N2/P), "
              "by increasing cost; * within error (z ≤ 2):", "",
              "| quantity | front | cheapest within error |", "|---|---|---|"]
    for q in QUANTITIES:
        pts = [p for p in points if p["quantity"] == q]
        front = ", ".join(f"{pts[i]['configuration']} ({fmt(pts[i]['cost_s'])} s, "
                          + dev_text(q, pts[i]["relative_error"])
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
