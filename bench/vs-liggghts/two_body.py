#!/usr/bin/env python3
"""Two-body trajectories in chuteflow and LIGGGHTS 3.8, side by side (docs/validation.md).

One sphere of diameter d against one fixed base sphere of diameter 2 d (infinite mass), vertical
gravity, the scene's law (E = 1e7 Pa, nu = 0.3, e_n = 0.5, mu = 0.5, LIGGGHTS damping,
dt = tau/3120), in each code from the same start: chuteflow through the engine
(build/bin/chuteflow_two_body, bench/vs-liggghts/two_body.cpp), LIGGGHTS through
bench/reference/liggghts/two_body.in. Per case it prints the largest difference over the
trajectory of velocity [sqrt(g d)], spin [1/tau], force [m g] and torque [m g d], each beside the
largest value of that quantity, and the sphere's last state in both codes. The discretisation
error is measured beside it: each code is rerun at dt/2 and the change of its last state is
printed (the codes agree to discretisation error when their difference at dt is no larger).

Usage: bench/vs-liggghts/two_body.py [--build DIR] [--damping liggghts|calibrated] [--case NAME]
Plain Python (no numpy).
"""
import argparse
import math
import os
import subprocess
import tempfile

D, G, RHO = 1.0e-3, 9.81, 2500.0
TAU = math.sqrt(D / G)
SPEED = math.sqrt(G * D)
MG = RHO * math.pi / 6.0 * D ** 3 * G

# name: start (x, y relative to the base centre [d]), velocity (vx, vy [sqrt(g d)]), spin wz
# [1/tau], steps, steps between samples. The top of the base sphere is at y = 1.5 for a touch.
CASES = {
    "normal": dict(x=0.0, y=1.51, vx=0.0, vy=-1.0, wz=0.0, steps=400, every=2),
    "oblique-stick": dict(x=0.0, y=1.51, vx=0.3, vy=-1.0, wz=0.0, steps=400, every=2),
    "oblique-slide": dict(x=0.0, y=1.51, vx=2.0, vy=-1.0, wz=0.0, steps=400, every=2),
    "spin": dict(x=0.0, y=1.51, vx=0.0, vy=-1.0, wz=5.0, steps=400, every=2),
    "slide-roll": dict(x=0.0, y=1.502, vx=0.7, vy=0.0, wz=0.0, steps=6240, every=20),
}
COLUMNS = ["x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz", "fx", "fy", "fz", "tx", "ty", "tz"]


STEPS_PER_TAU = 3120


def refined(case, factor):
    """The case at dt / factor: the same times sampled."""
    return {**case, "steps": case["steps"] * factor, "every": case["every"] * factor,
            "steps_per_tau": STEPS_PER_TAU * factor}


def by_time(rows, steps_per_tau):
    """Rows keyed by time in units of the coarse dt (an integer), so runs at dt and dt/2 align."""
    factor = round(steps_per_tau / STEPS_PER_TAU)
    return {step // factor: row for step, row in rows.items() if step % factor == 0}


def chuteflow_run(binary, case, damping):
    args = [binary, "--damping", damping] + [
        f"--{k.replace('_', '-')}={v}" for k, v in case.items()]
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    rows = {}
    for line in out.splitlines():
        values = line.split()
        rows[int(values[0])] = [float(v) for v in values[1:]]
    return by_time(rows, case["steps_per_tau"])


def liggghts_run(script, case, work):
    dump = os.path.join(work, "two_body.dump")
    args = ["liggghts", "-echo", "none", "-log", "none", "-in", script,
            "-var", "dump", dump, "-var", "nsteps", str(case["steps"])]
    for k in ("x", "y", "vx", "vy", "wz", "every", "steps_per_tau"):
        args += ["-var", k, str(case[k])]
    subprocess.run(args, check=True, capture_output=True, text=True)
    scale = [D] * 3 + [SPEED] * 3 + [1.0 / TAU] * 3 + [MG] * 3 + [MG * D] * 3
    rows = {}
    with open(dump) as f:
        lines = f.read().splitlines()
    for k, line in enumerate(lines):
        if line.startswith("ITEM: TIMESTEP"):
            step = int(lines[k + 1])
        elif line.startswith("ITEM: ATOMS"):
            values = [float(v) for v in lines[k + 1].split()[1:]]
            rows[step] = [v / s for v, s in zip(values, scale)]
    return by_time(rows, case["steps_per_tau"])


def norm(values):
    return math.sqrt(sum(v * v for v in values))


def last_change(a, b):
    """|v| and |w| change of the last common state of two runs."""
    last = max(set(a) & set(b))
    return norm([x - y for x, y in zip(a[last][3:6], b[last][3:6])]), \
        norm([x - y for x, y in zip(a[last][6:9], b[last][6:9])])


def compare(name, ours, theirs, ours_fine, theirs_fine):
    steps = sorted(set(ours) & set(theirs))
    groups = {"v": slice(3, 6), "w": slice(6, 9), "f": slice(9, 12), "t": slice(12, 15)}
    parts = []
    for key, cols in groups.items():
        diff = max(norm([a - b for a, b in zip(ours[s][cols], theirs[s][cols])]) for s in steps)
        scale = max(norm(theirs[s][cols]) for s in steps)
        parts.append(f"max|d{key}| {diff:.2e} (of {scale:.3g})")
    print(f"{name:14s} " + "  ".join(parts))
    last = steps[-1]
    for code, rows in (("chuteflow", ours), ("liggghts", theirs)):
        v, w = rows[last][3:6], rows[last][6:9]
        print(f"  {code:9s} step {last}: v = ({v[0]:+.6f}, {v[1]:+.6f}) w_z = {w[2]:+.6f}")
    for label, a, b in (("chuteflow - liggghts at dt", ours, theirs),
                        ("chuteflow dt - dt/2", ours, ours_fine),
                        ("liggghts dt - dt/2", theirs, theirs_fine)):
        dv, dw = last_change(a, b)
        print(f"  last state, {label:27s}: |dv| {dv:.2e}  |dw| {dw:.2e}")


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(os.path.dirname(here))
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build", default=os.path.join(root, "build"))
    p.add_argument("--damping", default="liggghts", choices=["liggghts", "calibrated"])
    p.add_argument("--case", action="append", choices=sorted(CASES))
    args = p.parse_args()
    binary = os.path.join(args.build, "bin", "chuteflow_two_body")
    script = os.path.join(root, "bench", "reference", "liggghts", "two_body.in")
    with tempfile.TemporaryDirectory() as work:
        for name in args.case or CASES:
            coarse, fine = refined(CASES[name], 1), refined(CASES[name], 2)
            compare(name, chuteflow_run(binary, coarse, args.damping),
                    liggghts_run(script, coarse, work), chuteflow_run(binary, fine, args.damping),
                    liggghts_run(script, fine, work))


if __name__ == "__main__":
    main()
