#!/usr/bin/env python3
"""One number style and one set of column names across the record tables of every command,
for every shipped problem (problems/*.cfg): peaks, modes, envelope, frf, sweep and pareto as
tables and as CSV, and whatif's frequency rows.

Checked against the one list COLUMNS below: every column name is in it (or is a design target
or an at_X_ column); the table and the CSV have the same column names (pareto: the table's
"#" is the CSV's "point", its "note" stands for the CSV's marks); no name appears twice; every
cell of a table column has the column's style (frequencies in Hz with 4 decimals, positions in
m with 3, response values with 7 significant digits, ...); a unit in a title line is one of
the unit texts of the quantities.

usage: number_style_test.py EQTUNE_BINARY SOURCE_DIR      Prints "N passed, N failed".
"""
import csv
import glob
import io
import os
import re
import subprocess
import sys

passed = failed = 0

HZ, M, SCI = r"-?\d+\.\d{4}", r"-?\d+\.\d{3}", r"-?\d\.\d{6}e[-+]\d{2}"
COLUMNS = {
    # frequencies: Hz, 4 decimals
    "frequency_Hz": HZ, "peak1_frequency_Hz": HZ, "peak2_frequency_Hz": HZ,
    # positions: m, 3 decimals
    "position_m": M, "x_m": M, "peak1_position_m": M, "peak2_position_m": M,
    # response values: 7 significant digits
    "value": SCI, "prominence": SCI, "envelope_max": SCI, "peak1": SCI, "peak2": SCI, "re": SCI,
    "im": SCI, "magnitude": SCI, "objective": SCI, "peak_max": SCI,
    # the comfort and stroke objectives (a pareto front of them): 7 significant digits too
    "sperling_max": SCI, "wb_rms_max": SCI, "wk_rms_max": SCI, "stroke_max_mm": SCI,
    "phase_deg": r"-?\d+\.\d{3}",
    "body_share": r"\d\.\d{3}", "bogie_share": r"\d\.\d{3}", "unit_share": r"\d\.\d{3}",
    "mode": r"\d+", "order": r"\d+", "point": r"\d+", "#": r"\d+",
    "label": r"(peak1|peak2)?", "kind": r"[a-z_]+", "unit": r"\S*", "feasible": r"yes|no",
    "violated": r".*", "note": r".*",
    # CSV only (pareto's marks)
    "shown": r"[01]", "knee": r"[01]", "peak_jump": r".*",
}
DESIGN = r"-?\d+(\.\d+)?(e[-+]\d+)?"  # a design variable: %.6g of its target's unit
UNITS = {"m/m", "(m/s)/m", "(m/s²)/m"}
FOOTERS = ("envelope_max =", "shown:", "knee:", "hypervolume", "algorithm:", "design ", "peak jump:")


def check(cond, what):
    global passed, failed
    if cond:
        passed += 1
    else:
        failed += 1
        print("FAIL", what)
    return cond


def style_of(name):
    if name in COLUMNS:
        return COLUMNS[name]
    if re.fullmatch(r"at_[-0-9.e+]+_max", name):
        return SCI
    if re.fullmatch(r"at_[-0-9.e+]+_frequency_Hz", name):
        return HZ
    if "." in name or "*" in name:
        return DESIGN
    return None


def run(exe, *args):
    p = subprocess.run([exe, *args], capture_output=True, text=True, timeout=600)
    return p.returncode, p.stdout, p.stderr


def parse_table(text):
    """(title lines, header names, rows of cells) of a table for people."""
    lines = text.splitlines()
    titles = [l for l in lines if l.startswith("#") and not re.match(r"^#\s{2,}", l)]
    body = [l for l in lines if not (l.startswith("#") and l in titles)]
    header = body[0].split()
    rows = []
    for l in body[1:]:
        if not l.strip() or l.startswith(FOOTERS):
            break
        cells = l.split(None, len(header) - 1)
        if header[0] == "label" and len(cells) == len(header) - 1:
            cells = [""] + l.split()  # a peak that is neither peak1 nor peak2: no label
        rows.append(cells + [""] * (len(header) - len(cells)))
    return titles, header, rows


def check_command(exe, label, args, pareto=False):
    rc, table, err = run(exe, *args, "--quiet")
    rc2, text, err2 = run(exe, *args, "--quiet", "--format", "csv")
    if not check(rc in (0, 3) and rc2 in (0, 3), "%s: runs (%d, %d: %s)" % (label, rc, rc2, (err or err2).strip())):
        return
    titles, header, rows = parse_table(table)
    csv_header = next(csv.reader(io.StringIO(text)))
    check(len(set(csv_header)) == len(csv_header), "%s: no duplicate CSV column (%s)" % (label, csv_header))
    check(len(set(header)) == len(header), "%s: no duplicate table column (%s)" % (label, header))
    want = list(csv_header)
    if pareto:
        want = ["#" if c == "point" else c for c in want if c not in ("shown", "knee", "peak_jump")] + ["note"]
    check(header == want, "%s: the table's columns are the CSV's (%s vs %s)" % (label, header, csv_header))
    for name in set(header) | set(csv_header):
        check(style_of(name) is not None, "%s: column %r is in the list" % (label, name))
    bad = []
    for r in rows:
        for name, cell in zip(header, r):
            st = style_of(name)
            if st and cell not in ("-", "") and not re.fullmatch(st, cell):
                bad.append("%s=%r" % (name, cell))
    check(rows and not bad, "%s: %d rows in the number style of their columns %s" % (label, len(rows), bad[:5]))
    for t in titles:
        for unit in re.findall(r"\[([^\]]*)\]", t):
            check(unit in UNITS or re.fullmatch(r"[-0-9., ]+", unit),
                  "%s: the unit text %r is a quantity's (%s)" % (label, unit, t))


def main():
    exe, src = sys.argv[1], sys.argv[2]
    problems = sorted(glob.glob(os.path.join(src, "problems", "*.cfg")))
    check(len(problems) >= 8, "shipped problems found (%d)" % len(problems))
    for p in problems:
        name = os.path.basename(p)
        text = open(p, encoding="utf-8").read()
        check_command(exe, name + " peaks", ["peaks", p])
        check_command(exe, name + " modes", ["modes", p, "--count", "4"])
        check_command(exe, name + " envelope", ["envelope", p, "--freq", "5,7.5,12"])
        check_command(exe, name + " frf", ["frf", p, "--freq", "7.5,12", "--at", "0,5"])
        m = re.search(r'target\s*=\s*"([^"]+)";\s*min\s*=\s*([-0-9.e]+);\s*max\s*=\s*([-0-9.e]+);', text)
        if m:
            target, lo, hi = m.group(1), float(m.group(2)), float(m.group(3))
            vary = "%s=%r,%r" % (target, lo, 0.5 * (lo + hi))
            check_command(exe, name + " sweep", ["sweep", p, "--vary", vary, "--set", "analysis.step_Hz=0.05"])
            check_command(exe, name + " pareto", ["pareto", p, "--set", "optimize.algorithm.max_evaluations=40",
                                                  "--set", "analysis.step_Hz=0.05"], pareto=True)
    # whatif: the frequency rows in Hz with 4 decimals, the values with 7 significant digits
    rc, out, err = run(exe, "whatif", os.path.join(src, "problems", "paper.cfg"), "--set", "equipment.eq1.position_m=17")
    rows = []
    for l in out.splitlines()[2:]:  # the comparison table, up to the next table's header
        r = l.split()
        if len(r) < 4 or not re.match(r"[-+]?\d", r[1]):
            break
        rows.append(r)
    check(rc == 0 and rows and all(re.fullmatch(HZ, r[1]) and re.fullmatch(HZ, r[2]) for r in rows if r[0].endswith("_frequency_Hz"))
          and all(re.fullmatch(SCI, r[1]) for r in rows if not r[0].endswith("_frequency_Hz")),
          "whatif: frequencies %s, values %s (%s)" % (HZ, SCI, out))
    print("%d passed, %d failed" % (passed, failed))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
