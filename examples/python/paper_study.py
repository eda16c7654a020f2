"""The paper vehicle from Python: tune its common suspension frequency, sweep that frequency,
and plot the envelopes before and after tuning (saved to a file, not shown).

    PYTHONPATH=build-python/python python3 examples/python/paper_study.py [OUT.png]

(build-python configured with -DEQTUNE_PYTHON=ON; see docs/python.md.) The vehicle is Table 2
of "Research on the Influence of Under-Chassis Equipment Parameters and Distribution on Car
Body Vibration of High-Speed Railway Vehicle", its three units on mounts of one common
frequency (problems/paper-tune.cfg: the frequency between 2 and 20 Hz)."""
import os
import sys

import matplotlib

matplotlib.use("Agg")  # write a file; no display needed
import matplotlib.pyplot as plt  # noqa: E402

import eqtune  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
PROBLEM = os.path.join(HERE, "..", "..", "problems", "paper-tune.cfg")
out_png = sys.argv[1] if len(sys.argv) > 1 else "paper-envelopes.png"

with eqtune.load(PROBLEM) as p:
    # 1. tune: the recommended common frequency and the range within 5 % of the optimum
    t = p.tune()
    r = t["ranges"]["*.frequency_Hz"]
    print("tuned: %.3f Hz (5 %% range %.3f-%.3f Hz), envelope_max %.4g -> %.4g"
          % (r["recommended"], r["low"], r["high"], t["start"]["envelope_max"], t["envelope_max"]))

    # 2. sweep the common frequency: a dict of arrays (pandas.DataFrame(s) takes it as it is)
    s = p.sweep({"*.frequency_Hz": "4:12:0.5"})
    for f, e, p1, p2 in zip(s["*.frequency_Hz"], s["envelope_max"], s["peak1"], s["peak2"]):
        print("  %5.2f Hz  envelope_max %.4g  peak1 %.4g  peak2 %.4g" % (f, e, p1, p2))

    # 3. the envelopes as given and tuned
    before = p.envelope()
    p.set("equipment.eq1.frequency_Hz", r["recommended"])
    p.set("equipment.eq2.frequency_Hz", r["recommended"])
    p.set("equipment.eq3.frequency_Hz", r["recommended"])
    after = p.envelope()
    assert abs(p.evaluate("envelope_max") - t["envelope_max"]) <= 1e-12 * t["envelope_max"]

fig, ax = plt.subplots(figsize=(8, 4.5))
ax.plot(before["frequency_Hz"], before["value"], label="mounts at 8 Hz (as given)")
ax.plot(after["frequency_Hz"], after["value"], label="tuned: %.2f Hz" % r["recommended"])
ax.set_xlabel("frequency (Hz)")
ax.set_ylabel("envelope of |H| (displacement per unit track amplitude)")
ax.set_title("Paper vehicle: upper envelope over the body")
ax.legend()
fig.tight_layout()
fig.savefig(out_png, dpi=120)
print("wrote", out_png)
