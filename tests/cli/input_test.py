#!/usr/bin/env python3
"""Input mistakes caught, through the command line:

  - plausibility warnings: each value outside the range of real rail vehicles (body mass per
    metre, EI, bogie mass, primary and secondary stiffness, mount frequency, body length)
    computes anyway (exit 0) and says so once on stderr, naming FILE:LINE of the value, the key
    and the likely slip; no shipped problem gets one;
  - a file with every length in mm is refused naming body.length_m (the key the user wrote),
    not the default analysis.response_step_m;
  - did you mean: a mistyped --set key, option and command get the intended name;
  - keep_out_around_bogies_m: the same front as the zones written by hand, and zones that
    follow the bogies when --set moves them.

usage: input_test.py EQTUNE_BINARY SOURCE_DIR      Prints "N passed, N failed".
"""
import glob
import json
import os
import re
import sys
import tempfile
import functools

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import eqtest  # noqa: E402 (tests/common/eqtest.py: check, run, the tally)
from eqtest import check, finish  # noqa: E402


run = functools.partial(eqtest.run, timeout=600)


def main():
    exe, src = sys.argv[1], sys.argv[2]
    paper = open(os.path.join(src, "problems", "paper.cfg"), encoding="utf-8").read()
    # (key, line text in paper.cfg, replacement, slip named)
    cases = [
        ("body.mass_kg", "mass_kg = 30000.0;", "mass_kg = 38;", "tonnes as kg?"),
        ("body.bending_stiffness_Nm2", "bending_stiffness_Nm2 = 3.96e9;", "bending_stiffness_Nm2 = 4.5e3;",
         "MN·m² as N·m²?"),
        ("bogies.mass_kg", "mass_kg = 2200.0;", "mass_kg = 2.2;", "tonnes as kg?"),
        ("bogies.primary.stiffness_N_m", "primary   = { stiffness_N_m = 2.0e6;", "primary   = { stiffness_N_m = 2000;",
         "kN/m (or N/mm) as N/m?"),
        ("bogies.secondary.stiffness_N_m", "secondary = { stiffness_N_m = 2.6e5;", "secondary = { stiffness_N_m = 260;",
         "kN/m (or N/mm) as N/m?"),
        ("equipment.eq2.frequency_Hz", None, None, "rad/s as Hz?"),
        ("body.length_m", "length_m = 25.0;", "length_m = 2500.0;", "cm as m?"),
    ]
    with tempfile.TemporaryDirectory() as tmp:
        for key, old, new, slip in cases:
            text = paper
            if key == "equipment.eq2.frequency_Hz":
                # the second unit's mount, 8 Hz typed as rad/s
                lines = text.split("\n")
                i = next(i for i, l in enumerate(lines) if 'name = "eq2"' in l)
                j = next(j for j in range(i, len(lines)) if "frequency_Hz = 8.0" in lines[j])
                lines[j] = lines[j].replace("frequency_Hz = 8.0", "frequency_Hz = 50.27")
                text, line = "\n".join(lines), j + 1
            else:
                check(old in text, "paper.cfg has %r" % old)
                line = text[:text.index(old)].count("\n") + 1
                text = text.replace(old, new, 1)
                if key == "body.length_m":  # a length in cm, with a response step that suits it
                    text = text.replace("response_step_m = 0.1;", "response_step_m = 10.0;")
                    text = text.replace("positions_m = [21.5, 3.5];", "positions_m = [2150.0, 350.0];")
            path = os.path.join(tmp, key.replace(".", "-") + ".cfg")
            open(path, "w", encoding="utf-8").write(text)
            rc, out, err = run(exe, "peaks", path)
            # the plausibility warnings (envelope warnings about the result may follow)
            warnings = [l for l in err.splitlines() if l.startswith("eqtune: warning: ") and ": found " in l]
            check(rc == 0 and "peak1" in out, "%s implausible: computed anyway (exit %d: %s)" % (key, rc, err.strip()))
            ours = [w for w in warnings if (" %s: found " % key) in w]
            check(len(ours) == 1, "%s: warned once (%r)" % (key, warnings))
            check(ours and ("%s:%d: %s: found" % (path, line, key)) in ours[0],
                  "%s: the warning names %s:%d and the key (%r)" % (key, os.path.basename(path), line, ours))
            check(ours and ours[0].endswith(slip), "%s: the likely slip %r (%r)" % (key, slip, ours))
            # a body in cm is also 100 times lighter per metre: that is said too
            others = [w for w in warnings if w not in ours and not (key == "body.length_m" and " body.mass_kg: " in w)]
            check(not others, "%s: no other plausibility warning (%r)" % (key, others))
            check("warning" not in out, "%s: the warning is not repeated in the table" % key)
        # every warning at once, through --set: each named, with "--set" for a line
        rc, out, err = run(exe, "modes", os.path.join(src, "problems", "paper.cfg"), "--count", "1",
                           "--set", "body.mass_kg=38", "--set", "bogies.mass_kg=2.2")
        check(rc == 0 and err.count("eqtune: warning: ") == 2 and "--set body.mass_kg=38: body.mass_kg" in err,
              "--set values warned, the override named (%s)" % err.strip())

    # a mount stated by its stiffness is judged by the frequency it gives, under its own key:
    # robust-stiffness.cfg's eq2 (1.2e7 N/m on 5000 kg, 7.8 Hz) is plausible; 1.2e7 typed as
    # 12 (MN/m as N/m) gives 0.0078 Hz and one warning naming stiffness_N_m
    stiff = os.path.join(src, "tests", "data", "good", "robust-stiffness.cfg")
    rc, out, err = run(exe, "modes", stiff, "--count", "1")
    check(rc == 0 and "warning" not in err, "a plausible stiffness: no warning (%s)" % err.strip())
    rc, out, err = run(exe, "modes", stiff, "--count", "1", "--set", "equipment.eq2.stiffness_N_m=12")
    check(rc == 0 and err.count("eqtune: warning: ") == 1
          and "equipment.eq2.stiffness_N_m: found 0.0077969" in err and "frequency_Hz" not in err,
          "an implausible stiffness: one warning naming stiffness_N_m (%s)" % err.strip())

    # no shipped problem, and no problem of the suite's good inputs, is implausible
    for f in sorted(glob.glob(os.path.join(src, "problems", "*.cfg"))
                    + glob.glob(os.path.join(src, "tests", "data", "good", "*.cfg"))):
        rc, out, err = run(exe, "modes", f, "--count", "1")
        check(rc == 0 and "warning" not in err, "%s: no plausibility warning (%s)" % (os.path.basename(f), err.strip()))

    # every length in mm: the length is named, not the default response step
    mm = os.path.join(src, "tests", "data", "bad", "lengths-in-mm.cfg")
    rc, out, err = run(exe, "peaks", mm)
    check(rc == 2 and out == "" and err.count("\n") == 1, "lengths in mm: exit 2, one line (%d: %r)" % (rc, err))
    check("lengths-in-mm.cfg:4: body.length_m: found 25000" in err and "mm as m?" in err
          and "response_step_m: found" not in err, "lengths in mm: body.length_m named at its line (%s)" % err.strip())

    # did you mean
    cfg = os.path.join(src, "problems", "paper.cfg")
    for args, want in ((["peaks", cfg, "--set", "equipment.eq1.mass=3400"], "did you mean mass_kg?"),
                       (["peaks", cfg, "--set", "body.lenght_m=26"], "did you mean length_m?"),
                       (["peaks", cfg, "--set", "equipment.eq1.frequency=9"], "did you mean frequency_Hz?"),
                       (["peaks", cfg, "--fromat", "json"], "did you mean --format?"),
                       (["sweep", cfg, "--vray", "eq1.position_m=13:14:1"], "did you mean --vary?"),
                       (["peak", cfg], "did you mean peaks?"),
                       (["optimise", cfg], "did you mean optimize?")):
        rc, out, err = run(exe, *args)
        check(rc == 2 and want in err and out == "", "%s: %r (%d: %s)" % (" ".join(args[:1] + args[2:]), want, rc, err.strip()))
    rc, out, err = run(exe, "xyz", cfg)
    check(rc == 2 and "did you mean" not in err and "commands: frf" in err, "unknown command xyz: the list, no guess")

    # keep_out_around_bogies_m: the zones of paper-pareto.cfg are its bogies at 21.5 and 3.5 m, 1.6 m each side
    with tempfile.TemporaryDirectory() as tmp:
        par = open(os.path.join(src, "problems", "paper-pareto.cfg"), encoding="utf-8").read()
        old = "keep_out_m = ( [1.9, 5.1], [19.9, 23.1] );"
        check(old in par, "paper-pareto.cfg has its keep-out zones")
        rel = os.path.join(tmp, "around.cfg")
        open(rel, "w").write(par.replace(old, "keep_out_around_bogies_m = 1.6;"))
        runs = [run(exe, "pareto", p, "--format", "json") for p in (os.path.join(src, "problems", "paper-pareto.cfg"), rel)]
        fronts = [json.loads(o)["front"] if rc == 0 else None for rc, o, _ in runs]
        check(fronts[0] and fronts[0] == fronts[1], "keep_out_around_bogies_m = 1.6: the front of the zones written by hand")
        rc, out, err = run(exe, "optimize", rel, "--format", "json", "--set", "bogies.positions_m=[20.0, 5.0]",
                           "--set", "optimize.algorithm.max_evaluations=20")
        names = [c["name"] for c in json.loads(out)["constraints"]] if rc in (0, 3) else []
        check(any("keep-out [18.4, 21.6]" in n for n in names) and any("keep-out [3.4, 6.6]" in n for n in names)
              and not any("19.9" in n for n in names),
              "keep_out_around_bogies_m: the zones follow the bogies moved by --set (%s)" % names)
        open(rel, "w").write(par.replace(old, "keep_out_around_bogies_m = 0;"))
        rc, out, err = run(exe, "pareto", rel)
        check(rc == 2 and re.search(r"around\.cfg:\d+: optimize\.constraints\.keep_out_around_bogies_m: found 0", err),
              "keep_out_around_bogies_m = 0 refused at its line (%s)" % err.strip())
    return finish()


if __name__ == "__main__":
    sys.exit(main())
