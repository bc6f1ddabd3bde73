#!/usr/bin/env python3
"""Summarises bench/vs-liggghts/run.sh's results_procs*.tsv (one or several files), regime by
regime: per code and process count the median particle-steps/s with its range, particle-steps
per CPU-second (process CPU time, setup included), neighbour-list rebuilds per 1000 steps, peak
RSS, host steal and load, and where the time goes (the reference codes' own breakdown; chuteflow's
from run.sh --profile, the file RESULTS_phases.tsv beside the results). The last lines are
`speedup_vs_liggghts[REGIME]: X`, chuteflow / LIGGGHTS median particle-steps per CPU-second on
one thread / one rank (the wall-clock ratio is printed before them)."""
import csv
import os
import re
import statistics
import sys


def n_steps(row):
    """Particle-steps of a run: loop seconds x particle-steps per second."""
    return float(row["loop_s"]) * float(row["particle_steps_per_s"])


def span(values, scale=1.0, digits=3):
    return (f"{statistics.median(values) / scale:.{digits}f} "
            f"[{min(values) / scale:.{digits}f} - {max(values) / scale:.{digits}f}]")


def median_phases(strings):
    """The median share of each phase over runs ("pairs 94.1 % | other 5.9 %" strings)."""
    shares = {}
    for text in strings:
        for name, value in re.findall(r"([a-z ]+?) ([0-9.]+) %", text):
            shares.setdefault(name.strip(), []).append(float(value))
    return " | ".join(f"{name} {statistics.median(v):.1f} %" for name, v in shares.items())


def read_rows(paths):
    rows, phases = [], {}
    for path in paths:
        with open(path) as f:
            for row in csv.DictReader(f, delimiter="\t"):
                row.setdefault("regime", "early")  # results of run.sh before it had regimes
                rows.append(row)
        profile = path[:-len(".tsv")] + "_phases.tsv" if path.endswith(".tsv") else None
        if profile and os.path.exists(profile):
            for line in open(profile):
                regime, code, text = line.rstrip("\n").split("\t")
                phases[(regime, code)] = text
    return rows, phases


def summarize_regime(regime, rows, phases):
    groups = {}
    for row in rows:
        groups.setdefault((row["code"], int(row["procs"])), []).append(row)
    medians, cpu_medians = {}, {}
    print(f"regime {regime} (median [min - max] over repeats):")
    for (code, procs), runs in sorted(groups.items()):
        rate = [float(r["particle_steps_per_s"]) for r in runs]
        per_cpu = [n_steps(r) / float(r["cpu_s"]) for r in runs]
        rss = [float(r["peak_rss_kb"]) / 1024 for r in runs]
        steal = [float(r["steal_pct"]) for r in runs]
        load = [float(r["load1"]) for r in runs]
        rebuilds = [1000 * float(r["rebuilds"]) / float(r["steps"]) for r in runs
                    if r.get("rebuilds") not in (None, "", "-")]
        medians[(code, procs)] = statistics.median(rate)
        cpu_medians[(code, procs)] = statistics.median(per_cpu)
        print(f"  {code:9s} {procs} proc: {span(rate, 1e6)} M particle-steps/s, n = {len(runs)}; "
              f"per CPU-second {span(per_cpu, 1e6)} M; peak RSS {statistics.median(rss):6.1f} MB; "
              + (f"rebuilds / 1000 steps {span(rebuilds, 1, 1)}; " if rebuilds else "")
              + f"steal {span(steal, 1, 1)} %; load {min(load):.2f} - {max(load):.2f}")
        breakdown = phases.get((regime, code)) if code == "chuteflow" else median_phases(
            r["phases"] for r in runs if r.get("phases", "-") != "-")
        if breakdown and procs == 1:
            print(f"  {code:9s} time: {breakdown}")
    for code in sorted({c for c, _ in groups}):
        if (code, 1) in medians and (code, 2) in medians:
            # On a loaded host the wall-clock ratio measures the CPU share; 2 x the ratio of the
            # rates per CPU-second is the speedup two free cores would give, if the work per
            # CPU-second stays what it was (waiting that burns CPU lowers it, sleeping does not).
            print(f"  {code}: 2 procs / 1 proc = {medians[(code, 2)] / medians[(code, 1)]:.2f} "
                  "(wall clock); per CPU-second "
                  f"{cpu_medians[(code, 2)] / cpu_medians[(code, 1)]:.2f}, i.e. "
                  f"{2 * cpu_medians[(code, 2)] / cpu_medians[(code, 1)]:.2f}x on two free cores")
    # One-thread runs pinned to a core (run.sh): the ratio on each core alone, since a VM's
    # cores need not run at the same speed.
    cores = sorted({r.get("core", "all") for r in rows if int(r["procs"]) == 1} - {"all"})
    for core in cores:
        per_core = {}
        for code in ("chuteflow", "liggghts"):
            runs = [r for r in rows if r["code"] == code and int(r["procs"]) == 1
                    and r.get("core") == core]
            if runs:
                per_core[code] = statistics.median(n_steps(r) / float(r["cpu_s"]) for r in runs)
        if len(per_core) == 2:
            print(f"  one thread / one rank on core {core}: chuteflow / LIGGGHTS per CPU-second "
                  f"{per_core['chuteflow'] / per_core['liggghts']:.2f}")
    if ("chuteflow", 1) in medians and ("liggghts", 1) in medians:
        # One thread holds at most one core, so its CPU seconds are the time it really ran: the
        # wall time it would take on an idle host, whatever share a loaded host gave it.
        print("  wall-clock ratio (1 thread / 1 rank; limited by the CPU share when load > "
              f"cores): {medians[('chuteflow', 1)] / medians[('liggghts', 1)]:.2f}")
        return f"{cpu_medians[('chuteflow', 1)] / cpu_medians[('liggghts', 1)]:.2f}"
    return "n/a (no one-thread runs of both codes)"


def main(paths):
    rows, phases = read_rows(paths)
    regimes = list(dict.fromkeys(r["regime"] for r in rows))
    speedups = {regime: summarize_regime(regime, [r for r in rows if r["regime"] == regime],
                                         phases) for regime in regimes}
    for regime, speedup in speedups.items():
        print(f"speedup_vs_liggghts[{regime}]: {speedup}")


if __name__ == "__main__":
    main(sys.argv[1:])
