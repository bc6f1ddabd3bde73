#!/usr/bin/env python3
"""Where a run's time goes, in the phases of the issue's table: pairs, list builds, reordering,
integration, sampling, setup, waiting, other.

  phases.py chuteflow PERF_REPORT   `perf report --sort symbol --stdio` of a chuteflow run
                                    (run.sh --profile records one per regime, untimed)
  phases.py liggghts LOG            the timing breakdown LIGGGHTS or LAMMPS prints after a run

chuteflow has no timers in its step loop; the phases come from its functions' sampled self
time, each function named once in PHASES below (an inlined helper counts in its caller).
LIGGGHTS' and LAMMPS' own sections map as Pair -> pairs, Neigh -> list builds (their binning
and reordering are inside it), Modify (LAMMPS; in LIGGGHTS' Other) -> integration, Comm and
Output -> other. Prints one line: `phases: pairs 81.2 % | list builds 9.0 % | ...`.
"""
import re
import sys

# The first pattern that matches a symbol names its phase.
PHASES = [
    ("pairs", r"pair_pass|evaluate_batch|fill_touching|flush_batch|scatter_batch|cross_pass|"
              r"add_cross_pairs|fetch_records_beyond|HertzMindlin"),
    ("list builds", r"NeighborList|append_rows|build_rows|begin_rebuild|finish_rebuild|"
                    r"carry_contacts|clear_contacts|adopt_|bin_by_height|find_contact|"
                    r"build_list|adopt_list"),
    ("reordering", r"reorder|morton|permute"),
    ("integration", r"gather_sweep|kick_drift|bin_displacements|GatherKernel"),
    ("sampling", r"measure::|profile_|kinetic_energy|surface_height"),
    ("setup", r"deserialize|serialize|Reader::|io::|^main$|"
              r"from_chars|strtod|_dl_|ld-linux|import_contacts|export_contacts|pack|unpack"),
    ("waiting", r"PassProgress|StepBarrier|wait_for|sched_yield|futex|gomp_|GOMP_|omp_"),
]
ORDER = [name for name, _ in PHASES] + ["other"]


def chuteflow_phases(path):
    shares = dict.fromkeys(ORDER, 0.0)
    for line in open(path):
        match = re.match(r"\s*([0-9.]+)%\s+\[(.)\]\s+(.*?)\s*(?:-\s+-\s*)?$", line)
        if not match:
            continue
        percent, space, symbol = float(match.group(1)), match.group(2), match.group(3)
        phase = "other" if space == "k" else next(
            (name for name, pattern in PHASES if re.search(pattern, symbol)), "other")
        shares[phase] += percent
    return shares


def reference_phases(path):
    """LIGGGHTS: 'Pair  time (%) = 2.8 (94.1)'; LAMMPS: 'Pair    | ... | 93.87'."""
    shares = dict.fromkeys(ORDER, 0.0)
    mapping = {"Pair": "pairs", "Neigh": "list builds", "Modify": "integration"}
    for line in open(path):
        match = (re.match(r"(\w+)\s+time \(%\) = \S+ \(([0-9.]+)\)", line)
                 or re.match(r"(\w+)\s*\|.*\|\s*([0-9.]+)\s*$", line))
        if match and match.group(1) in ("Pair", "Neigh", "Comm", "Outpt", "Output", "Modify",
                                        "Other"):
            shares[mapping.get(match.group(1), "other")] += float(match.group(2))
    return shares


def format_phases(shares):
    return " | ".join(f"{name} {shares[name]:.1f} %" for name in ORDER if shares[name] >= 0.05)


def main(argv):
    if len(argv) != 3 or argv[1] not in ("chuteflow", "liggghts", "lammps"):
        sys.exit("usage: phases.py chuteflow|liggghts|lammps FILE")
    shares = chuteflow_phases(argv[2]) if argv[1] == "chuteflow" else reference_phases(argv[2])
    print("phases: " + format_phases(shares))


if __name__ == "__main__":
    main(sys.argv)
