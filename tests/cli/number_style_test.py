#!/usr/bin/env python3
"""One number style and one set of column names across the record tables of every command,
for every shipped problem (problems/*.cfg): peaks, modes, envelope, frf, sweep, pareto and
robust as tables and as CSV, whatif's frequency rows, and the tables of optimize, tune and
comfort (the design, the suspension frequencies, the tuned-absorber estimate, the peaks of the
design, the mounts, the constraints' slacks, comfort's indices and mounts) with their CSVs'
column names.

Checked against the one list COLUMNS below: every column name is in it (or is a design target
or an at_X_ column); the table and the CSV have the same column names (pareto: the table's
"#" is the CSV's "point", its "note" stands for the CSV's marks); no name appears twice; every
cell of a table column has the column's style (frequencies in Hz with 4 decimals, positions in
m with 3, response values with 7 significant digits, ...); a unit in a title line is one of
the unit texts of the quantities.

usage: number_style_test.py EQTUNE_BINARY SOURCE_DIR      Prints "N passed, N failed".
"""
import csv
import functools
import glob
import io
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import eqtest  # noqa: E402 (tests/common/eqtest.py: check, run, the tally)
from eqtest import check, finish  # noqa: E402


HZ, M, SCI = r"-?\d+\.\d{4}", r"-?\d+\.\d{3}", r"-?\d\.\d{6}e[-+]\d{2}"
DESIGN = r"-?\d+(\.\d+)?(e[-+]\d+)?"  # a design variable: %.6g of its target's unit
RATIO = r"\d+(\.\d+)?(e-\d+)?"  # a mass or damping ratio: %.4g
PCT = r"[-+]\d+\.\d"  # a difference in per cent: 1 decimal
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
    "label": r"(peak1|peak2)?", "kind": r"[a-z_0-9]+", "unit": r"\S*", "feasible": r"yes|no",
    "violated": r".*", "note": r".*",
    # robust: the case, and the statistics of a kind (response values)
    "case": r"\S+", "nominal": SCI, "robust": SCI, "min": SCI, "max": SCI, "mean": SCI, "std": SCI,
    # comfort: speeds in km/h with 1 decimal, index values and mount strokes/sags with 7
    # significant digits (as the comfort and stroke objectives above)
    "speed_kmh": r"\d+\.\d", "index": r"[a-z_]+_(m_s2|wz)", "worst": SCI, "centre": SCI,
    "a_rms_m_s2": SCI, "wb_rms_m_s2": SCI, "wk_rms_m_s2": SCI, "sperling_wz": SCI,
    "stroke_3sigma_mm": SCI, "static_deflection_mm": SCI, "verdict": r".*", "verdict (worst)": r".*",
    # optimize and tune CSVs: a design's target and value (a design variable or an objective)
    "design": r"start|best|alternative\d+", "target": r"\S+", "recommended": DESIGN, "low": DESIGN,
    "high": DESIGN,
    # CSV only (pareto's marks)
    "shown": r"[01]", "knee": r"[01]", "peak_jump": r".*",
}
UNITS = {"m/m", "(m/s)/m", "(m/s²)/m"}
COMFORT = re.compile(r'(objective|kind)\s*=\s*"(sperling|wb_rms|wk_rms|a_rms|stroke)', re.I)
FOOTERS = ("robust ", "envelope_max =", "value =", "shown:", "knee:", "hypervolume", "algorithm:", "design ", "peak jump:")


def style_of(name):
    if name in COLUMNS:
        return COLUMNS[name]
    if re.fullmatch(r"p\d\d", name):  # robust's quantiles
        return SCI
    if re.fullmatch(r"at_[-0-9.e+]+_max", name):
        return SCI
    if re.fullmatch(r"at_[-0-9.e+]+_frequency_Hz", name):
        return HZ
    if "." in name or "*" in name:
        return DESIGN
    return None


run = functools.partial(eqtest.run, timeout=600)


def parse_table(text):
    """(title lines, header names, rows of cells) of a table for people."""
    lines = text.splitlines()
    titles = [l for l in lines if l.startswith("#") and not re.match(r"^#\s{2,}", l)]
    body = [l for l in lines if not (l.startswith("#") and l in titles)]
    header = body[0].split()
    rows = []
    for l in body[1:]:
        if not l.strip() or l.startswith(FOOTERS) or re.match(r"^\S+: \S+ driven by", l):  # robust's notes
            break
        cells = l.split(None, len(header) - 1)
        if header[0] == "label" and len(cells) == len(header) - 1:
            cells = [""] + l.split()  # a peak that is neither peak1 nor peak2: no label
        rows.append(cells + [""] * (len(header) - len(cells)))
    return titles, header, rows


# optimize.robust's line after a table: the design's nominal and robust values, 7 significant
# digits, and each case's (robust_block.c)
ROBUST_LINE = re.compile(r"robust \S+( design \d+| before| after)?: nominal %s, robust %s \((\S+ over \d+ samples|no scatter)"
                         r"(; \S+ %s)(, \S+ %s)*; (worst case|weighted mean|one case)\)" % (SCI, SCI, SCI, SCI))


def check_robust_lines(label, table):
    for line in table.splitlines():
        if line.startswith("robust ") and ": nominal " in line:
            check(ROBUST_LINE.fullmatch(line) is not None, "%s: the robust line in the number style (%r)" % (label, line))


def check_command(exe, label, args, pareto=False):
    rc, table, err = run(exe, *args, "--quiet")
    check_robust_lines(label, table)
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

# The tables of optimize, tune and comfort, whose headings are phrases for people: each by the
# start of its header line, the heading's units in brackets, and each row's cells (the row split
# on blanks; "name" is one or more words that end where the numbers begin).
TEXT, NAME = r"\S+", None
BLOCKS = {
    "variable ": ([], [TEXT, "num", "num"]),  # a design variable (%.6g) or the objective (SCI)
    "suspension frequency ": (["Hz", "Hz", "Hz"], [TEXT, HZ, HZ, HZ]),
    "tuned-absorber estimate ": (["Hz", "Hz", "Hz"], [TEXT, RATIO, HZ, HZ, HZ, PCT, RATIO, RATIO, PCT]),
    "peaks of the design ": ([], ["label", HZ, SCI, M, SCI]),
    "mount (elastic units) ": (["Hz", "Hz", "N/m", "N/m"], [TEXT, TEXT, HZ, HZ, SCI, SCI]),
    "constraints (slack >= 0 is satisfied) ": ([], [NAME, "slack", r"m|Hz|mm|kg", r"ok|VIOLATED"]),
    "speed_kmh index ": ([], [COLUMNS["speed_kmh"], COLUMNS["index"], SCI, M, SCI, "rest"]),
    "index ": ([], [COLUMNS["index"], SCI, M, COLUMNS["speed_kmh"], "rest"]),
    "speed_kmh unit ": ([], [COLUMNS["speed_kmh"], TEXT, HZ, SCI, SCI]),
}
HEADINGS = {
    "suspension frequency ": ["suspension frequency", "recommended [Hz]", "5 % range low [Hz]", "high [Hz]"],
    "tuned-absorber estimate ": ["tuned-absorber estimate", "mass ratio", "f_b [Hz]", "estimate [Hz]",
                                 "recommended [Hz]", "f diff %", "zeta estimate", "zeta", "zeta diff %"],
    "peaks of the design ": ["peaks of the design", "frequency_Hz", "value", "position_m", "prominence"],
    "constraints (slack >= 0 is satisfied) ": ["constraints (slack >= 0 is satisfied)", "slack", "unit", "status"],
}
SLACK = {"m": M, "Hz": HZ, "mm": SCI, "kg": DESIGN}  # a slack in the style of its quantity
ENDS = ("(", "#", "robust ", "range:", "note:", "envelope peaks:", "alternatives", "algorithm:", "value =", "NO ",
        "conflicts:", "feasible", "infeasible")


def row_ok(spec, line):
    """whether one row of a table has the cells of its spec"""
    if spec[0] is NAME:  # words, then as many cells as the rest of the spec
        cells = line.rsplit(None, len(spec) - 1)
        if len(cells) != len(spec):
            return False
        name, slack, unit, status = cells
        return bool(re.fullmatch(spec[2], unit) and re.fullmatch(SLACK[unit], slack) and re.fullmatch(spec[3], status))
    n = len(spec) - 1 if spec[-1] == "rest" else len(spec)
    cells = line.split(None, n)
    if spec[0] == "label" and len(cells) == n - 1:
        cells = [""] + cells  # a peak that is neither peak1 nor peak2
    if spec[-1] == "rest":
        cells = cells[:n]
    if len(cells) != n:
        return False
    for st, c in zip(spec, cells):
        if st == "label":
            st = r"(peak1|peak2)?"
        elif st == "num":  # the objective's row is a response value, a design variable's %.6g
            st = DESIGN if ("." in cells[0] or "*" in cells[0]) else SCI
        if not re.fullmatch(st, c) and not (c == "-" and st not in (TEXT, "label")):  # "-": no value
            return False
    return True


def check_blocks(label, out, expect):
    """every table of BLOCKS in the output for people: heading units and every row's style;
    the tables in expect are there"""
    lines = out.splitlines()
    found = set()
    i = 0
    while i < len(lines):
        head = next((h for h in BLOCKS if lines[i].startswith(h)), None)
        if head is None or (head == "index " and not lines[i].split()[1:2] == ["worst"]):
            i += 1
            continue
        found.add(head)
        if head in HEADINGS:  # phrases with blanks: the header is these, in order, once each
            hs = HEADINGS[head]
            check(len(set(hs)) == len(hs) and re.fullmatch(r"\s+".join(re.escape(h).replace(r"\ ", r"\s+") for h in hs),
                                                           lines[i].strip()) is not None,
                  "%s: the headings are %s, no name twice (%r)" % (label, hs, lines[i]))
        if head in ("speed_kmh index ", "index ", "speed_kmh unit "):  # headings that are column names
            for name in re.split(r"\s+(?!\()", lines[i].strip()):
                check(style_of(name) is not None, "%s: column %r is in the list" % (label, name))
        units, spec = BLOCKS[head]
        check(re.findall(r"\[([^\]]*)\]", lines[i]) == units or (head.startswith("constraints") and not units),
              "%s: %r: the units of the headings are %s" % (label, lines[i], units))
        rows, bad = 0, []
        i += 1
        while i < len(lines) and lines[i].strip() and not lines[i].startswith(ENDS) \
                and not any(lines[i].startswith(h) for h in BLOCKS if h not in ("index ",)) \
                and not re.match(r"^[a-z_]+: ", lines[i]) and not re.match(r"^\s+[A-Za-z]", lines[i]):
            rows += 1
            if not row_ok(spec, lines[i]):
                bad.append(lines[i])
            i += 1
        check(rows and not bad, "%s: %r: %d rows in the style of their columns %s" % (label, head.strip(), rows, bad[:3]))
    for h in expect:
        check(h in found, "%s: the table %r is there" % (label, h.strip()))
    hz = re.findall(r"@ (\S+) Hz", out)
    check(all(re.fullmatch(HZ, f) for f in hz), "%s: peak frequencies after @ in Hz with 4 decimals %s" % (label, hz))
    for v in re.findall(r"^  \d+\. [a-z_]+ (\S+):", out, re.M):  # an alternative's objective
        check(re.fullmatch(SCI, v), "%s: an alternative's objective %r has 7 significant digits" % (label, v))


def check_records(exe, label, args, expect):
    """a command whose CSV is a different record from its tables: the CSV's column names are in
    the list, once each; the tables for people in their styles"""
    rc, table, err = run(exe, *args, "--quiet")
    check_robust_lines(label, table)
    rc2, text, err2 = run(exe, *args, "--quiet", "--format", "csv")
    if not check(rc in (0, 3) and rc2 in (0, 3), "%s: runs (%d, %d: %s)" % (label, rc, rc2, (err or err2).strip())):
        return
    csv_header = next(csv.reader(io.StringIO(text)))
    check(len(set(csv_header)) == len(csv_header), "%s: no duplicate CSV column (%s)" % (label, csv_header))
    for name in csv_header:
        check(style_of(name) is not None, "%s: CSV column %r is in the list" % (label, name))
    check_blocks(label, table, expect)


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
        budget = ["--set", "optimize.algorithm.max_evaluations=%d" % (40 if COMFORT.search(text) else 200)]
        if re.search(r"^\s*optimize\s*=", text, re.M):
            check_records(exe, name + " optimize", ["optimize", p, *budget],
                          ["variable ", "peaks of the design ", "mount (elastic units) ", "constraints (slack >= 0 is satisfied) "])
        check_records(exe, name + " tune", ["tune", p, *budget],
                      ["suspension frequency ", "tuned-absorber estimate ", "peaks of the design ", "mount (elastic units) "])
        check_command(exe, name + " robust", ["robust", p, *budget])
        if re.search(r"^\s*comfort\s*=", text, re.M):
            check_records(exe, name + " comfort", ["comfort", p], ["speed_kmh index ", "index ", "speed_kmh unit "])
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
    return finish()


if __name__ == "__main__":
    sys.exit(main())
