#!/usr/bin/env python3
"""The reference cases (tests/data/reference, copied verbatim from an independent implementation):
generated vehicles whose FRF, envelope, peaks and natural frequencies were computed by an
independent implementation. Runs the eqtune command on each and compares:

  FRF and envelope   1e-6 relative to the largest value (the reference's own FE-checked accuracy
                     is ~1e-5; its exact solution agrees with ours far better)
  envelope position  equal
  peaks              every peak: frequency to 1e-4 Hz, height to 1e-4 relative; peak1/peak2 the
                     same (unless the 2nd and 3rd most prominent are within 10 % of each other,
                     where the README says the choice is fragile: then the whole list decides)
  prominence         the reference locates valley minima less precisely than we do (its valley
                     values lie between the grid minimum and the true minimum, see
                     docs/model.md): ours must be >= the reference's (a lower true valley can
                     only raise the prominence) and within 1e-3 of envelope_max of it
  envelope_max       1e-4 relative
  modes              one for one and in order (same count below 100 Hz), each to 1e-5 relative

usage: reference_cases.py EQTUNE_BINARY DATA_DIR
Prints "N passed, N failed"; exit status 1 on any failure.
"""
import glob
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import eqtest  # noqa: E402 (tests/common/eqtest.py: check, run, the tally)
from eqtest import check, finish  # noqa: E402


def run(exe, *args):
    p = subprocess.run([exe, *args, "--format", "json"], capture_output=True, text=True, timeout=120)
    if p.returncode != 0:
        raise RuntimeError("%s %s: exit %d: %s" % (exe, " ".join(args), p.returncode, p.stderr))
    return json.loads(p.stdout)


def fmt_list(xs):
    return ",".join(repr(float(x)) for x in xs)


def main():
    exe, data = sys.argv[1], sys.argv[2]
    cases = sorted(glob.glob(os.path.join(data, "case*.cfg")))
    check(len(cases) >= 10, "at least ten reference cases found in %s" % data)
    for cfg in cases:
        name = os.path.basename(cfg)
        ref = json.load(open(cfg.replace(".cfg", ".expected.json")))
        # FRF
        fr = ref["frf"]
        got = run(exe, "frf", cfg, "--at", fmt_list(fr["x_m"]), "--freq", fmt_list(fr["frequency_Hz"]))
        scale = max(abs(complex(r, i)) for rr, ii in zip(fr["re"], fr["im"]) for r, i in zip(rr, ii))
        worst = 0.0
        for k, pt in enumerate(got["points"]):
            for i in range(len(fr["frequency_Hz"])):
                d = abs(complex(pt["re"][i], pt["im"][i]) - complex(fr["re"][i][k], fr["im"][i][k]))
                worst = max(worst, d / scale)
        check(worst <= 1e-6, "%s: FRF within 1e-6 of the largest value (worst %.2e)" % (name, worst))
        # envelope
        en = ref["envelope"]
        got = run(exe, "envelope", cfg, "--freq", fmt_list(en["frequency_Hz"]))
        scale = max(en["value"])
        worst = max(abs(a - b) / scale for a, b in zip(got["value"], en["value"]))
        check(worst <= 1e-6, "%s: envelope within 1e-6 (worst %.2e)" % (name, worst))
        check(all(abs(a - b) < 1e-9 for a, b in zip(got["position_m"], en["position_m"])),
              "%s: envelope positions %s == %s" % (name, got["position_m"], en["position_m"]))
        # peaks
        got = run(exe, "peaks", cfg)
        emax = ref["envelope_max"]
        check(abs(got["envelope_max"] - emax) <= 1e-4 * emax,
              "%s: envelope_max %.10g vs %.10g" % (name, got["envelope_max"], emax))
        rp, gp = ref["peaks"], got["peaks"]
        check(len(rp) == len(gp), "%s: %d peaks, reference %d" % (name, len(gp), len(rp)))
        for p in rp:
            m = [q for q in gp if abs(q["frequency_Hz"] - p["frequency_Hz"]) <= 1e-4]
            ok = len(m) == 1 and abs(m[0]["value"] - p["value"]) <= 1e-4 * p["value"]
            check(ok, "%s: peak at %.6f Hz (%.6g) found: %s" % (name, p["frequency_Hz"], p["value"], m))
            if ok:
                q = m[0]
                check(q["prominence"] >= p["prominence"] - 1e-9 * emax
                      and q["prominence"] - p["prominence"] <= 1e-3 * emax,
                      "%s: prominence at %.4f Hz: %.8g vs reference %.8g" %
                      (name, p["frequency_Hz"], q["prominence"], p["prominence"]))
                check(abs(q["position_m"] - p["position_m"]) < 1e-9,
                      "%s: peak position at %.4f Hz: %g vs %g" % (name, p["frequency_Hz"], q["position_m"], p["position_m"]))
        by_prom = sorted(rp, key=lambda p: -p["prominence"])
        fragile = len(by_prom) >= 3 and by_prom[2]["prominence"] >= 0.9 * by_prom[1]["prominence"]
        if not fragile:
            for key in ("peak1", "peak2"):
                r, g = ref[key], got[key]
                check((r is None) == (g is None) and (r is None or abs(r["frequency_Hz"] - g["frequency_Hz"]) <= 1e-4),
                      "%s: %s %s vs reference %s" % (name, key, g and g["frequency_Hz"], r and r["frequency_Hz"]))
        # modes: one for one, count included. The reference lists the lowest eight modes below
        # 100 Hz (case08 has only seven there; its eighth is at 133.7 Hz), so ours are cut the
        # same way before they are paired in order.
        want = ref["modes_Hz"]
        got = [g for g in run(exe, "modes", cfg, "--count", "8")["frequencies_Hz"] if g < 100.0]
        check(len(got) == len(want), "%s: %d modes below 100 Hz, reference %d" % (name, len(got), len(want)))
        for f, g in zip(want, got):
            check(abs(g - f) <= 1e-5 * f, "%s: mode %.8f Hz matched by %.8f" % (name, f, g))
    return finish()


if __name__ == "__main__":
    sys.exit(main())
