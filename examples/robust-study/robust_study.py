#!/usr/bin/env python3
"""The robust-design study of docs/robust-study.md: the paper's vehicle in service
(problems/paper-robust.cfg: mounts +-8 % normal, unit masses +-5 % uniform, tare and laden
+6 t), one mount frequency shared by the three units, scanned every 0.02 Hz from 4 to 14 Hz.

    examples/robust-study/robust_study.py build/eqtune [OUTDIR]

At each frequency `eqtune robust` gives every case's nominal envelope_max and its p95 over the
64 Latin-hypercube samples (the same samples at every frequency: common random numbers). The
script prints the nominal optimum (the tare vehicle as drawn, the paper's objective), the robust
optimum (the worst case's p95) and each one's value under the other criterion, the sensitivity
ranking at both, and writes OUTDIR/robust-study.csv and, when matplotlib is installed,
OUTDIR/robust-study.svg (default OUTDIR: docs/figures).
"""
import csv
import json
import os
import subprocess
import sys

SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PROBLEM = os.path.join("problems", "paper-robust.cfg")
UNITS = ("eq1", "eq2", "eq3")


def robust(exe, f_Hz):
    sets = []
    for u in UNITS:
        sets += ["--set", "equipment.%s.frequency_Hz=%r" % (u, f_Hz)]
    p = subprocess.run([exe, "robust", PROBLEM, "--format", "json", "--quiet"] + sets,
                       cwd=SRC, capture_output=True, text=True, check=True)
    return json.loads(p.stdout)


def row_of(f_Hz, d):
    row = {"frequency_Hz": f_Hz, "robust": d["value"]}
    for c in d["cases"]:
        row[c["name"] + "_nominal"] = c["nominal"]["envelope_max"]
        q = c["quantiles"]["envelope_max"]
        for k in ("p05", "p50", "p95"):
            row["%s_%s" % (c["name"], k)] = q[k]
    return row


def main():
    exe = os.path.abspath(sys.argv[1])
    out = os.path.abspath(sys.argv[2]) if len(sys.argv) > 2 else os.path.join(SRC, "docs", "figures")
    os.makedirs(out, exist_ok=True)
    freqs = [round(4.0 + 0.02 * k, 2) for k in range(501)]
    docs = {f: robust(exe, f) for f in freqs}
    rows = [row_of(f, docs[f]) for f in freqs]
    with open(os.path.join(out, "robust-study.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    nominal = min(rows, key=lambda r: r["tare_nominal"])
    worst_nominal = min(rows, key=lambda r: max(r["tare_nominal"], r["laden_nominal"]))
    best = min(rows, key=lambda r: r["robust"])
    print("scan: %d frequencies, 4-14 Hz every 0.02 Hz, %s" % (len(rows), PROBLEM))
    for label, r in (("nominal optimum (tare, as drawn)", nominal),
                     ("nominal optimum (worst of tare and laden, no scatter)", worst_nominal),
                     ("robust optimum (p95 over the samples, worst case)", best),
                     ("the paper's 8 Hz", next(r for r in rows if r["frequency_Hz"] == 8.0)),
                     ("10 Hz", next(r for r in rows if r["frequency_Hz"] == 10.0))):
        print("%-55s f = %5.2f Hz: tare nominal %.4f, laden nominal %.4f, tare p95 %.4f, laden p95 %.4f,"
              " robust %.4f" % (label, r["frequency_Hz"], r["tare_nominal"], r["laden_nominal"],
                                r["tare_p95"], r["laden_p95"], r["robust"]))
    within = [r["frequency_Hz"] for r in rows if r["robust"] <= 1.05 * best["robust"]]
    print("robust value within 5 %% of its optimum: %.2f to %.2f Hz" % (min(within), max(within)))
    for label, r in (("nominal optimum", nominal), ("robust optimum", best)):
        for c in docs[r["frequency_Hz"]]["cases"]:
            print("sensitivity at the %s (%.2f Hz), %s: %s" % (
                label, r["frequency_Hz"], c["name"],
                ", ".join("%s %+.2f" % (s["parameter"], s["spearman"]) for s in c["sensitivity"][:3])))
    try:
        import matplotlib
        matplotlib.use("Agg")
        matplotlib.rcParams["svg.hashsalt"] = "eqtune"  # the same file on every run
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: no figure")
        return 0
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    f = [r["frequency_Hz"] for r in rows]
    for case, colour in (("tare", "tab:blue"), ("laden", "tab:red")):
        ax.fill_between(f, [r[case + "_p05"] for r in rows], [r[case + "_p95"] for r in rows],
                        color=colour, alpha=0.18, lw=0, label="%s: 5-95 %% of the samples" % case)
        ax.plot(f, [r[case + "_nominal"] for r in rows], color=colour, lw=1.2, label="%s: nominal" % case)
    ax.plot(f, [r["robust"] for r in rows], color="black", lw=1.6, label="robust value (worst case's p95)")
    ax.axvline(nominal["frequency_Hz"], color="tab:blue", ls=":", lw=1)
    ax.axvline(best["frequency_Hz"], color="black", ls="--", lw=1)
    ax.axvspan(8.0, 10.0, color="0.85", alpha=0.5, lw=0, label='the paper\'s "8-10 Hz"')
    ax.set_xlabel("mount frequency of all three units (Hz)")
    ax.set_ylabel("envelope_max (m per m of track input)")
    ax.set_xlim(4, 14)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5, loc="upper left")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "robust-study.svg"), metadata={"Date": None})
    print("wrote %s" % os.path.join(out, "robust-study.svg"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
