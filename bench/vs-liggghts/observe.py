#!/usr/bin/env python3
"""Bulk observables of chute-flow snapshots, block-averaged, compared between codes.

Input: LIGGGHTS/LAMMPS `dump custom` files (SI; columns id diameter mass x y z vx vy vz
[omegax omegay omegaz]) of the flowing particles, one per code, given as CODE=PATH; chuteflow's
bench driver writes the same format. TIMESTEP counts steps of tau/3120 from the tilt.

Per snapshot, in the units of dem/units.h (d, m, sqrt(d/g)):
  h      free-surface height: the (x, z) plane cut into square columns of side ~2 d, the highest
         particle top (y + r) in each non-empty column, averaged over columns (as chuteflow's
         surface_height in dem/state.h);
  phi    bulk solids fraction of the slab h/4 <= y <= 3h/4 (exact sphere-slab volumes), the
         middle half of the layer, clear of the base and the free surface;
  v_s    surface velocity: mean v_x of the particles whose centre lies above h - 2 d;
  ke     kinetic energy per particle, (1/N) sum m |v|^2 / 2 in m g d (translational), and
  ke_rot the rotational part (1/N) sum (1/5) m r^2 |w|^2 (when the dump has omegas).
Steady window: snapshots with t >= steady_from, cut into B contiguous blocks; the value is the
mean of the block means; its error sigma is the larger of stdev(block means) / sqrt(B) and
sqrt(var 2 t_int / n) (t_int the integrated autocorrelation time of the series, n snapshots),
since blocks shorter than a few t_int understate the error; the drift (last block mean - first)
shows whether the window really is steady.
Ensembles: a code named on several dumps (CODE=PATH1 CODE=PATH2 ..., independent beds or seeds
run with one protocol) is reported as the mean over its runs of each run's window mean, with
sigma the larger of stdev(run means) / sqrt(runs) (the spread of independent runs, which includes
the slow swings that one run's blocks understate) and rms(single-run sigma) / sqrt(runs) (a floor:
the spread of 2-4 runs is itself uncertain by 40-70 %).
Two codes agree when |a - b| <= 2 sqrt(sigma_a^2 + sigma_b^2).
Plain Python (no numpy).
"""
import argparse
import math
import statistics

D, G, STEPS_PER_TAU = 1.0e-3, 9.81, 3120
SURFACE_DEPTH = 2.0   # d below the free surface


def frames(path):
    """Yields (step, box_x, box_z, columns, rows) for each snapshot of a dump file."""
    with open(path) as f:
        it = iter(f)
        for line in it:
            if line.startswith("ITEM: TIMESTEP"):
                step = int(next(it))
            elif line.startswith("ITEM: NUMBER OF ATOMS"):
                count = int(next(it))
            elif line.startswith("ITEM: BOX BOUNDS"):
                bounds = [tuple(map(float, next(it).split()[:2])) for _ in range(3)]
            elif line.startswith("ITEM: ATOMS"):
                columns = line.split()[2:]
                rows = [row.split() for _, row in zip(range(count), it)]
                if len(rows) < count:
                    return  # a last frame still being written
                yield (step, (bounds[0][1] - bounds[0][0]) / D, (bounds[2][1] - bounds[2][0]) / D,
                       columns, rows)


def cap_volume(r, depth):
    """Volume of the part of a sphere of radius r below a plane `depth` above its bottom."""
    depth = min(max(depth, 0.0), 2.0 * r)
    return math.pi * depth * depth * (3.0 * r - depth) / 3.0


def slab_volume(y, r, y_lo, y_hi):
    return cap_volume(r, y_hi - (y - r)) - cap_volume(r, y_lo - (y - r))


def surface_height(xs, ys, zs, rs, box_x, box_z):
    nx, nz = max(1, round(box_x / 2.0)), max(1, round(box_z / 2.0))
    top = {}
    for x, y, z, r in zip(xs, ys, zs, rs):
        key = (int((x % box_x) / box_x * nx) % nx, int((z % box_z) / box_z * nz) % nz)
        top[key] = max(top.get(key, -math.inf), y + r)
    return statistics.fmean(top.values())


def observe(columns, rows, box_x, box_z):
    c = {name: i for i, name in enumerate(columns)}
    speed_unit = math.sqrt(G * D)
    xs = [float(r[c["x"]]) / D for r in rows]
    ys = [float(r[c["y"]]) / D for r in rows]
    zs = [float(r[c["z"]]) / D for r in rows]
    rs = [0.5 * float(r[c["diameter"]]) / D for r in rows]
    # m in units of m = rho pi d^3 / 6: (2 r)^3 for every sphere of the one density
    ms = [(2.0 * r) ** 3 for r in rs]
    vx = [float(r[c["vx"]]) / speed_unit for r in rows]
    v2 = [sum((float(r[c[k]]) / speed_unit) ** 2 for k in ("vx", "vy", "vz")) for r in rows]
    h = surface_height(xs, ys, zs, rs, box_x, box_z)
    y_lo, y_hi = 0.25 * h, 0.75 * h
    solid = sum(slab_volume(y, r, y_lo, y_hi) for y, r in zip(ys, rs))
    phi = solid / (box_x * box_z * (y_hi - y_lo))
    top = [v for v, y in zip(vx, ys) if y >= h - SURFACE_DEPTH]
    out = {"h": h, "phi": phi, "v_s": statistics.fmean(top),
           "ke": statistics.fmean(0.5 * m * s for m, s in zip(ms, v2))}
    if "omegax" in c:
        tau = math.sqrt(D / G)
        w2 = [sum((float(r[c[k]]) * tau) ** 2 for k in ("omegax", "omegay", "omegaz")) for r in rows]
        out["ke_rot"] = statistics.fmean(0.2 * m * r * r * w for m, r, w in zip(ms, rs, w2))
    return out


def block_average(values, blocks):
    """(mean of the block means, its error, drift): drift is the last block mean minus the first,
    a check that the window is steady (a drift well beyond the error means it is not)."""
    size = len(values) // blocks
    if size == 0:
        raise SystemExit(f"observe.py: {len(values)} snapshots in the steady window, need >= {blocks}")
    means = [statistics.fmean(values[b * size:(b + 1) * size]) for b in range(blocks)]
    block_error = statistics.stdev(means) / math.sqrt(blocks)
    return (statistics.fmean(means), max(block_error, correlated_error(values)),
            means[-1] - means[0])


def correlated_error(values):
    """Error of the mean of a correlated series, sqrt(var 2 t_int / n), with t_int the integrated
    autocorrelation time (in samples) summed up to the first non-positive autocorrelation."""
    n = len(values)
    mean = statistics.fmean(values)
    var = statistics.pvariance(values, mean)
    if var == 0.0:
        return 0.0
    t_int = 0.5
    for lag in range(1, n // 2):
        acf = sum((values[i] - mean) * (values[i + lag] - mean) for i in range(n - lag)) / ((n - lag) * var)
        if acf <= 0.0:
            break
        t_int += acf
    return math.sqrt(var * 2.0 * t_int / n)


def ensemble(code_runs):
    """One code's result: the single run's block average, or over several runs the mean of the
    run means with the error of their spread (see the module docstring)."""
    keys = [k for k in code_runs[0] if k != "n"]
    n = sum(r["n"] for r in code_runs)
    if len(code_runs) == 1:
        return {**code_runs[0], "runs": 1, "n": n}
    out = {"runs": len(code_runs), "n": n, "run_means": {}, "run_sigma": {}}
    for k in keys:
        means = [r[k][0] for r in code_runs]
        spread = statistics.stdev(means) / math.sqrt(len(means))
        floor = math.sqrt(statistics.fmean(r[k][1] ** 2 for r in code_runs) / len(means))
        out[k] = (statistics.fmean(means), max(spread, floor),
                  statistics.fmean(r[k][2] for r in code_runs))
        out["run_means"][k] = means
        out["run_sigma"][k] = statistics.fmean(r[k][1] for r in code_runs)
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dumps", nargs="+", help="CODE=PATH")
    p.add_argument("--steady-from", type=float, default=200.0, help="start of the steady window [tau]")
    p.add_argument("--steady-until", type=float, default=math.inf,
                   help="end of the steady window [tau] (to compare runs of unequal length)")
    p.add_argument("--blocks", type=int, default=5)
    p.add_argument("--series", help="write every snapshot's observables to this TSV")
    args = p.parse_args()

    runs, series = {}, []
    for spec in args.dumps:
        code, path = spec.split("=", 1)
        steady = {}
        for step, box_x, box_z, columns, rows in frames(path):
            t = step / STEPS_PER_TAU
            obs = observe(columns, rows, box_x, box_z)
            series.append((code, len(runs.get(code, [])), t, obs))
            if args.steady_from <= t <= args.steady_until:
                for k, v in obs.items():
                    steady.setdefault(k, []).append(v)
        run = {k: block_average(v, args.blocks) for k, v in steady.items()}
        run["n"] = len(steady.get("phi", []))
        runs.setdefault(code, []).append(run)
    results = {code: ensemble(code_runs) for code, code_runs in runs.items()}

    if args.series:
        keys = ["h", "phi", "v_s", "ke", "ke_rot"]
        with open(args.series, "w") as out:
            out.write("code\trun\tt\t" + "\t".join(keys) + "\n")
            for code, run, t, obs in series:
                out.write(f"{code}\t{run}\t{t:.3f}\t" + "\t".join(f"{obs.get(k, math.nan):.6g}" for k in keys) + "\n")

    keys = ["phi", "v_s", "ke", "ke_rot", "h"]
    print(f"steady window {args.steady_from} <= t <= {args.steady_until} tau, {args.blocks} blocks; "
          "value +- sigma (one run: larger of block and autocorrelation error; several runs: "
          "larger of the spread of the run means and the rms run sigma, / sqrt(runs))")
    for code, r in results.items():
        print(f"  {code:9s} ({r['runs']} run(s), {r['n']} snapshots): " + "  ".join(
            f"{k} = {r[k][0]:.4f} +- {r[k][1]:.4f}" for k in keys if k in r))
        print(f"  {'':9s} drift (last - first block, mean over runs): " + "  ".join(
            f"{k} {r[k][2]:+.4f}" for k in keys if k in r))
        if r["runs"] > 1:
            print(f"  {'':9s} run means: " + "  ".join(
                f"{k} " + ",".join(f"{m:.4f}" for m in r["run_means"][k]) for k in keys if k in r))
            print(f"  {'':9s} mean single-run sigma: " + "  ".join(
                f"{k} {r['run_sigma'][k]:.4f}" for k in keys if k in r))
    codes = list(results)
    for i, a in enumerate(codes):
        for b in codes[i + 1:]:
            verdicts = []
            for k in keys:
                if k in results[a] and k in results[b]:
                    (va, sa, _), (vb, sb, _) = results[a][k], results[b][k]
                    sigma = math.hypot(sa, sb)
                    z = abs(va - vb) / sigma if sigma > 0 else (0.0 if va == vb else math.inf)
                    verdicts.append(f"{k}: {va - vb:+.4f} ({z:.1f} sigma) {'agree' if z <= 2 else 'DIFFER'}")
            print(f"  {a} - {b}: " + "; ".join(verdicts))


if __name__ == "__main__":
    main()
