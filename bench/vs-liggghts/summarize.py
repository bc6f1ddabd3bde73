#!/usr/bin/env python3
"""Summarises bench/vs-liggghts/run.sh's results_procs*.tsv (one or several files): per code
and process count the median particle-steps/s with its range, particle-steps per CPU-second
(process CPU time, setup included), peak RSS, host steal and load; the last line is
`speedup_vs_liggghts: X`, chuteflow / LIGGGHTS median particle-steps per CPU-second on one
thread / one rank (the wall-clock ratio is printed before it)."""
import csv
import statistics
import sys


def n_steps(row):
    """Particle-steps of a run: loop seconds x particle-steps per second."""
    return float(row["loop_s"]) * float(row["particle_steps_per_s"])


def main(paths):
    rows = []
    for path in paths:
        with open(path) as f:
            rows += list(csv.DictReader(f, delimiter="\t"))
    groups = {}
    for row in rows:
        groups.setdefault((row["code"], int(row["procs"])), []).append(row)
    medians, cpu_medians = {}, {}
    print("summary (median [min - max] over repeats):")
    for (code, procs), runs in sorted(groups.items()):
        rate = [float(r["particle_steps_per_s"]) for r in runs]
        rss = [float(r["peak_rss_kb"]) / 1024 for r in runs]
        per_cpu = [n_steps(r) / float(r["cpu_s"]) for r in runs]
        steal = [float(r["steal_pct"]) for r in runs]
        load = [float(r["load1"]) for r in runs]
        medians[(code, procs)] = statistics.median(rate)
        cpu_medians[(code, procs)] = statistics.median(per_cpu)
        print(f"  {code:9s} {procs} proc: {statistics.median(rate) / 1e6:6.3f} M particle-steps/s "
              f"[{min(rate) / 1e6:.3f} - {max(rate) / 1e6:.3f}], n = {len(runs)}; "
              f"per CPU-second {statistics.median(per_cpu) / 1e6:.3f} M "
              f"[{min(per_cpu) / 1e6:.3f} - {max(per_cpu) / 1e6:.3f}]; "
              f"peak RSS {statistics.median(rss):6.1f} MB; steal {statistics.median(steal):.1f} % "
              f"[{min(steal):.1f} - {max(steal):.1f}]; load {min(load):.2f} - {max(load):.2f}")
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
        print("wall-clock ratio (1 thread / 1 rank; limited by the CPU share when load > cores): "
              f"{medians[('chuteflow', 1)] / medians[('liggghts', 1)]:.2f}")
        print("speedup_vs_liggghts: "
              f"{cpu_medians[('chuteflow', 1)] / cpu_medians[('liggghts', 1)]:.2f}")
    else:
        print("speedup_vs_liggghts: n/a (these results hold no one-thread runs of both codes)")


if __name__ == "__main__":
    main(sys.argv[1:])
