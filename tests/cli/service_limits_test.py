#!/usr/bin/env python3
"""Service limits through the command line (interface spec §5; docs/constraints.md):

- each limit no design can meet is refused up front with exit 3 and the reason;
- a stroke_max_mm objective on a problem without an elastic unit is exit 2, key and line named;
- `eqtune comfort` lists each unit's stroke and sag, and the sag is the closed form;
- the tuned-absorber estimate: one unit of mu <= 0.02 at mid-span, body loss factor 0.002, the
  exact optimum of frequency and damping ratio (both varied, envelope_max) lies within 2 % and
  5 % of the estimate;
- the Pareto front of sperling_max against stroke_max_mm on problems/paper-limits.cfg: every
  front point's two values are its design's own, as `eqtune comfort` computes them.

usage: service_limits_test.py EQTUNE_BINARY SOURCE_DIR      Prints "N passed, N failed".
"""
import json
import math
import os
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import eqtest  # noqa: E402 (tests/common/eqtest.py: check, run, the tally)
from eqtest import check, finish  # noqa: E402


def run(exe, *args):
    return eqtest.run(exe, *args, "--quiet", timeout=300)


SINGLE = """
body = { length_m = 25.0; mass_kg = 30000.0; bending_stiffness_Nm2 = 3.96e9;
  damping = { model = "loss_factor"; value = 0.002; }; };
bogies = { positions_m = [21.5, 3.5]; mass_kg = 2200.0; wheelset_half_spacing_m = 1.25;
  primary = { stiffness_N_m = 2.0e6; damping_Ns_m = 2.0e4; };
  secondary = { stiffness_N_m = 2.6e5; damping_Ns_m = 2.0e4; }; };
equipment = ( { name = "eq1"; mass_kg = 300.0; position_m = 12.5; mount = "elastic";
  frequency_Hz = 9.0; damping_ratio = 0.05; } );
excitation = { coherent = true; };
analysis = { band_Hz = [7.0, 12.0]; step_Hz = 0.01; response_step_m = 0.5; };
optimize = { objective = "envelope_max";
  variables = ( { target = "eq1.frequency_Hz"; min = 7.0; max = 11.0; },
                { target = "eq1.damping_ratio"; min = 0.01; max = 0.3; } );
  algorithm = { max_evaluations = 600; seed = 1; }; };
"""

RIGID = """
body = { length_m = 25.0; mass_kg = 30000.0; bending_stiffness_Nm2 = 3.96e9;
  damping = { model = "loss_factor"; value = 0.015; }; };
bogies = { positions_m = [21.5, 3.5]; mass_kg = 2200.0; wheelset_half_spacing_m = 1.25;
  primary = { stiffness_N_m = 2.0e6; damping_Ns_m = 2.0e4; };
  secondary = { stiffness_N_m = 2.6e5; damping_Ns_m = 2.0e4; }; };
equipment = ( { name = "eq1"; mass_kg = 300.0; position_m = 12.5; mount = "rigid"; } );
excitation = { speed_kmh = 300.0; };
track = { spectrum = "german_low"; };
optimize = {
  objective = "stroke_max_mm";
  variables = ( { target = "eq1.position_m"; min = 7.0; max = 14.0; } );
};
"""


def main():
    exe, src = sys.argv[1], sys.argv[2]
    limits = os.path.join(src, "problems", "paper-limits.cfg")

    # ---- each limit refused up front (exit 3) when no design in [4, 14] Hz can meet it
    for key, value, reason in [
        ("max_static_deflection_mm", "1", "every frequency of eq1 in [4, 14] Hz sags more than 1 mm"),
        ("min_bending_frequency_Hz", "12", "below min_bending_frequency_Hz = 12 Hz"),
        ("max_mount_stroke_mm", "0.01", "even with the stiffest mounts the variables allow"),
    ]:
        for cmd in ("optimize", "tune"):
            rc, out, err = run(exe, cmd, limits, "--set", f"optimize.constraints.{key}={value}")
            check(rc == 3, f"{cmd} {key}={value}: exit 3 (got {rc}: {err})")
            check("no design satisfies the constraints" in err and reason in err,
                  f"{cmd} {key}={value}: the reason on stderr ({err})")

    # ---- stroke_max_mm without an elastic unit: exit 2 naming the key and its line
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "rigid.cfg")
        with open(path, "w") as f:
            f.write(RIGID)
        rc, out, err = run(exe, "optimize", path)
        check(rc == 2 and out == "", f"stroke_max_mm on an all-rigid problem: exit 2 ({rc}: {err})")
        check(":11: optimize.objective" in err and "elastic unit" in err,
              f"the message names the line and the key ({err})")

    # ---- comfort lists each unit's stroke per speed and its static deflection
    rc, out, err = run(exe, "comfort", limits, "--format", "json", "--speeds", "250,300")
    check(rc == 0, f"comfort: exit 0 ({err})")
    doc = json.loads(out)
    mounts = doc.get("mounts", [])
    check([m["name"] for m in mounts] == ["eq1", "eq2", "eq3"], "comfort: the three mounts")
    for m in mounts:
        sag = 1000.0 * 9.80665 / (2.0 * math.pi * m["frequency_Hz"]) ** 2
        check(abs(m["static_deflection_mm"] - sag) <= 1e-12 * sag,
              f"{m['name']}: sag {m['static_deflection_mm']} is the closed form {sag}")
        check(len(m["stroke_mm"]) == 2 and all(s > 0 for s in m["stroke_mm"]),
              f"{m['name']}: one stroke per speed")
    rc, out, err = run(exe, "comfort", limits, "--speeds", "300")
    check(rc == 0 and "stroke_3sigma_mm" in out and "static_deflection_mm" in out,
          "comfort table: the mounts section")

    # ---- the fixed-point estimate against the exact optimum (one light unit at mid-span)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "single.cfg")
        with open(path, "w") as f:
            f.write(SINGLE)
        rc, out, err = run(exe, "optimize", path, "--format", "json")
        check(rc == 0, f"single unit optimize: exit 0 ({err})")
        doc = json.loads(out)
        fp = doc["fixed_point"]["eq1"]
        f_opt = doc["design"]["eq1.frequency_Hz"]
        z_opt = doc["design"]["eq1.damping_ratio"]
        check(0 < fp["mass_ratio"] <= 0.02, f"mu = {fp['mass_ratio']} <= 0.02")
        df = abs(f_opt - fp["frequency_Hz"]) / fp["frequency_Hz"]
        dz = abs(z_opt - fp["damping_ratio"]) / fp["damping_ratio"]
        check(df <= 0.02, f"exact optimum {f_opt} Hz within 2 % of the estimate {fp['frequency_Hz']} ({df:.4f})")
        check(dz <= 0.05, f"exact damping ratio {z_opt} within 5 % of the estimate {fp['damping_ratio']} ({dz:.4f})")
        check(abs(fp["frequency_difference_percent"] - 100 * (f_opt - fp["frequency_Hz"]) / fp["frequency_Hz"]) < 1e-9,
              "the printed difference is the recommendation's")
        # the search found an optimum: a step of 1 % either way in f or zeta is no better
        best = doc["value"]
        for target, x in (("eq1.frequency_Hz", f_opt), ("eq1.damping_ratio", z_opt)):
            for step in (0.99, 1.01):
                rc2, out2, _ = run(exe, "peaks", path, "--format", "json",
                                   "--set", f"equipment.eq1.frequency_Hz={f_opt}",
                                   "--set", f"equipment.eq1.damping_ratio={z_opt}",
                                   "--set", f"equipment.{target}={x * step}")
                check(rc2 == 0 and json.loads(out2)["envelope_max"] >= best * (1 - 1e-6),
                      f"{target} x {step}: no better than the optimum")
        rc, out, err = run(exe, "tune", path, "--format", "json")
        check(rc == 0 and "fixed_point" in json.loads(out), "tune prints the estimate in JSON")

    # ---- the isolation-versus-travel front on the shipped problem
    rc, out, err = run(exe, "pareto", limits, "--format", "json",
                       "--set", "optimize.algorithm.max_evaluations=80")
    check(rc == 0, f"pareto sperling_max vs stroke_max_mm: exit 0 ({err})")
    doc = json.loads(out)
    front = doc["front"]
    check(doc["objectives"] == ["sperling_max", "stroke_max_mm"] and len(front) >= 3,
          f"a front of the two objectives ({doc.get('objectives')}, {len(front)} points)")
    picks = [front[0], front[len(front) // 2], front[-1]]
    s_vals = [p["sperling_max"] for p in front]
    t_vals = [p["stroke_max_mm"] for p in front]
    order = sorted(range(len(front)), key=lambda i: s_vals[i])
    check(all(t_vals[order[i]] >= t_vals[order[i + 1]] for i in range(len(order) - 1)),
          "the front trades Sperling for stroke (sorted by Sperling, the stroke falls)")
    for p in picks:
        f = p["design"]["*.frequency_Hz"]
        sets = []
        for u in ("eq1", "eq2", "eq3"):
            sets += ["--set", f"equipment.{u}.frequency_Hz={f!r}"]
        rc, out, err = run(exe, "comfort", limits, "--format", "json", *sets)
        d = json.loads(out)
        wz = d["worst"]["sperling_wz"]["value"]
        stroke = max(max(m["stroke_mm"]) for m in d["mounts"])
        check(abs(wz - p["sperling_max"]) <= 1e-12 * wz,
              f"front point at {f} Hz: sperling_max {p['sperling_max']} is the design's own {wz}")
        check(abs(stroke - p["stroke_max_mm"]) <= 1e-12 * stroke,
              f"front point at {f} Hz: stroke_max_mm {p['stroke_max_mm']} is the design's own {stroke}")

    return finish()


if __name__ == "__main__":
    sys.exit(main())
