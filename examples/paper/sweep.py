#!/usr/bin/env python3
"""Parameter sweep for the paper's Figures 9-11, in the JSON form of `eqtune sweep`.

    sweep.py EQTUNE PROBLEM.cfg [--set KEY=VALUE ...] --vary TARGET=START:STOP:STEP
             [--vary TARGET=v1,v2,... ...] [--jobs N] --output FILE

If the binary has the `sweep` command (`EQTUNE sweep --help` exits 0), this runs it:
    EQTUNE sweep PROBLEM.cfg --set ... --vary ... --format json --quiet --output FILE
                 --threads N
Otherwise it evaluates the same grid point by point with `EQTUNE peaks --format json
--set ...` (the interface spec defines sweep's peak1/peak2/envelope_max as those of `peaks`)
and writes the same document:
    {"variables": [TARGET, ...],
     "rows": [{"values": [...], "envelope_max": v, "peak1": {...}|null, "peak2": {...}|null,
               "peaks": [...all envelope peaks...]}, ...]}
rows in grid order, the last --vary varying fastest (PAPER_SWEEP_FALLBACK=1 or
--force-fallback: always the loop).  The fallback adds "peaks" (every envelope
peak) to each row; the paper's "new peak" (Figures 7-8) is read from it when present.

Targets (interface spec section 2): NAME.position_m, NAME.mass_kg, NAME.frequency_Hz,
NAME.damping_ratio with NAME an equipment name, a comma list of names (eq1,eq3.mass_kg: one
variable setting all of them) or '*' (every unit; the fallback takes the unit names from
`eqtune frf --components` and assumes every unit has the parameter, which holds for
problems/paper.cfg, where all three units are elastic).

Python 3 standard library only.
"""
import argparse
import concurrent.futures
import json
import os
import subprocess
import sys


def grid_values(spec):
    """'a:b:s' (stop included, within 1e-9 of a step) or 'v1,v2,...'."""
    if ":" in spec:
        a, b, s = (float(t) for t in spec.split(":"))
        if s <= 0 or b < a:
            raise SystemExit("sweep.py: bad range %r" % spec)
        n = int((b - a) / s + 1e-9) + 1
        return [float("%.12g" % (a + i * s)) for i in range(n)]
    return [float(t) for t in spec.split(",")]


def has_sweep(eq):
    try:
        r = subprocess.run([eq, "sweep", "--help"], stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
    except OSError:
        return False
    return r.returncode == 0


def unit_names(eq, problem, sets):
    cmd = [eq, "frf", problem, "--components", "--freq", "10", "--format", "json", "--quiet"]
    for s in sets:
        cmd += ["--set", s]
    doc = json.loads(subprocess.check_output(cmd))
    return [u["name"] for u in doc.get("equipment", [])]


def fmt(v):
    return repr(float(v)) if v != int(v) else str(int(v))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("eqtune")
    ap.add_argument("problem")
    ap.add_argument("--set", action="append", default=[], dest="sets")
    ap.add_argument("--vary", action="append", default=[], required=True)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--output", required=True)
    ap.add_argument("--force-fallback", action="store_true",
                    help="use the peaks loop even when `eqtune sweep` exists")
    a = ap.parse_args()

    force = a.force_fallback or os.environ.get("PAPER_SWEEP_FALLBACK") == "1"
    if not force and has_sweep(a.eqtune):
        cmd = [a.eqtune, "sweep", a.problem, "--format", "json", "--quiet", "--output", a.output,
               "--threads", str(max(1, a.jobs))]
        for s in a.sets:
            cmd += ["--set", s]
        for v in a.vary:
            cmd += ["--vary", v]
        sys.stderr.write("sweep.py: eqtune sweep (%d variables)\n" % len(a.vary))
        subprocess.check_call(cmd)
        return

    targets, axes = [], []
    names = None
    for v in a.vary:
        t, _, spec = v.partition("=")
        who, _, param = t.rpartition(".")
        if who == "*":
            if names is None:
                names = unit_names(a.eqtune, a.problem, a.sets)
            units = names
        else:
            units = who.split(",")
        targets.append(t)
        axes.append((units, param, grid_values(spec)))

    points = [[]]
    for _, _, vals in axes:
        points = [p + [x] for p in points for x in vals]   # last axis fastest

    def run(values):
        cmd = [a.eqtune, "peaks", a.problem, "--format", "json", "--quiet"]
        for s in a.sets:
            cmd += ["--set", s]
        for (units, param, _), x in zip(axes, values):
            for u in units:
                cmd += ["--set", "equipment.%s.%s=%s" % (u, param, fmt(x))]
        d = json.loads(subprocess.check_output(cmd))
        return {"values": values, "envelope_max": d["envelope_max"], "peak1": d["peak1"],
                "peak2": d["peak2"], "peaks": d["peaks"]}

    sys.stderr.write("sweep.py: %d points through `eqtune peaks` (fallback), %d jobs\n"
                     % (len(points), a.jobs))
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, a.jobs)) as ex:
        rows = list(ex.map(run, points))
    tmp = a.output + ".tmp"
    with open(tmp, "w") as f:
        json.dump({"variables": targets, "rows": rows}, f)
        f.write("\n")
    os.replace(tmp, a.output)


if __name__ == "__main__":
    main()
