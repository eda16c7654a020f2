"""The Python binding (python/eqtune, docs/python.md) against the command.

Every function is checked against the JSON of `eqtune COMMAND --format json` for the same
problem and overrides: the same keys in the same order and the same numbers bit for bit (both
call the same C computation; the command writes the shortest decimal that reads back as the
same double, so json.loads recovers it exactly). Then the error kinds, Ctrl-C during a long
search, two threads at once, and freeing.

Run by ctest (the test `python`) with PYTHONPATH=BUILD/python and EQTUNE_CLI=BUILD/eqtune."""
import gc
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import eqtune

CLI = os.environ["EQTUNE_CLI"]
SRC = os.environ["EQTUNE_SOURCE_DIR"]


def prob(name):
    return os.path.join(SRC, "problems", name)


def cli(command, problem, *args, sets=(), expect=0):
    argv = [CLI, command, problem, "--format", "json", "--quiet"]
    for s in sets:
        argv += ["--set", s]
    argv += list(args)
    r = subprocess.run(argv, capture_output=True, text=True)
    assert r.returncode == expect, (argv, r.returncode, r.stderr)
    return json.loads(r.stdout) if r.stdout else None, r.stderr


def same(py, js, where="$"):
    """py (the binding's result) equals js (the command's document): keys in order, numbers
    bit for bit (NumPy arrays as lists), None for null."""
    if isinstance(js, dict):
        assert isinstance(py, dict), where
        assert list(py) == list(js), (where, list(py), list(js))
        for k in js:
            same(py[k], js[k], "%s.%s" % (where, k))
    elif isinstance(js, list):
        if isinstance(py, np.ndarray):
            assert py.ndim == 1 and py.dtype == np.float64, where
            py = py.tolist()
        assert isinstance(py, list) and len(py) == len(js), (where, py, js)
        for i, (a, b) in enumerate(zip(py, js)):
            same(a, b, "%s[%d]" % (where, i))
    elif isinstance(js, bool) or js is None or isinstance(js, str):
        assert py == js and type(py) is type(js), (where, py, js)
    else:
        assert isinstance(py, (int, float)) and not isinstance(py, bool), (where, py)
        assert float(py) == float(js), (where, py, js)


def overrides_of(sets):
    return dict(s.split("=", 1) for s in sets)


CASES = [("paper.cfg", ()), ("emu-trailer.cfg", ()), ("metro-19m.cfg", ()),
         ("paper.cfg", ("analysis.peak_pair=bending_split",)),
         ("paper-300kmh.cfg", ("analysis.quantity=acceleration",))]


# ---- the analysis commands ------------------------------------------------------------------

@pytest.mark.parametrize("name,sets", CASES)
def test_peaks(name, sets):
    js, _ = cli("peaks", prob(name), sets=sets)
    with eqtune.load(prob(name), overrides_of(sets)) as p:
        same(p.peaks(), js)


def test_peaks_warnings_are_the_commands():
    # emu-trailer's envelope_max sits at the band edge: the one warning the command gives
    js, _ = cli("peaks", prob("emu-trailer.cfg"))
    assert js["warnings"], "the case must have a warning to compare"
    with eqtune.load(prob("emu-trailer.cfg")) as p:
        assert p.peaks()["warnings"] == js["warnings"]


@pytest.mark.parametrize("name,sets", [
    ("emu-trailer-layout.cfg", ()),                  # the optimize section's objective: weighted
    ("paper.cfg", ("analysis.band_Hz=[9,20]",)),     # at the lower edge, with a remedy band
    ("paper.cfg", ("analysis.band_Hz=[3,7]",))])     # at the upper edge
def test_peaks_band_edge_sentences(name, sets):
    js, _ = cli("peaks", prob(name), sets=sets)
    assert js["warnings"] and "band edge" in js["warnings"][0], "the case must be at a band edge"
    with eqtune.load(prob(name), overrides_of(sets)) as p:
        same(p.peaks(), js)


@pytest.mark.parametrize("name,sets", CASES[:3])
def test_envelope_band_grid(name, sets):
    js, _ = cli("envelope", prob(name), sets=sets)
    with eqtune.load(prob(name), overrides_of(sets)) as p:
        same(p.envelope(), js)


def test_envelope_at_frequencies():
    js, _ = cli("envelope", prob("paper.cfg"), "--freq", "3.3,7.486,9,24.99")
    with eqtune.load(prob("paper.cfg")) as p:
        r = p.envelope([3.3, 7.486, 9, 24.99])
    same(r, js)
    assert isinstance(r["value"], np.ndarray)


@pytest.mark.parametrize("quantity", ["displacement", "velocity", "acceleration"])
def test_frf(quantity):
    x, f = [0, 1, 12.5, 25], [3, 5, 7.5, 9, 12.25, 25]
    js, _ = cli("frf", prob("paper.cfg"), "--at", ",".join(map(str, x)),
                "--freq", ",".join(map(str, f)), sets=["analysis.quantity=" + quantity])
    with eqtune.load(prob("paper.cfg"), {"analysis.quantity": quantity}) as p:
        h = p.frf(x, f)
    assert h.shape == (len(x), len(f)) and h.dtype == np.complex128
    assert js["quantity"] == quantity and js["frequency_Hz"] == f
    for k, pt in enumerate(js["points"]):
        assert pt["x_m"] == x[k]
        assert h[k].real.tolist() == pt["re"]
        assert h[k].imag.tolist() == pt["im"]


def test_frf_default_grid_against_envelope():
    # an independent path: the envelope at a frequency is the largest |H| over the response
    # points (0.1 m apart, both ends), which frf gives at those points
    with eqtune.load(prob("paper.cfg")) as p:
        f = [4.0, 7.486, 11.0]
        x = np.round(np.arange(0, 251) * 0.1, 10)
        h = p.frf(x, f)
        env = p.envelope(f)
    np.testing.assert_allclose(np.abs(h).max(axis=0), env["value"], rtol=1e-12)


@pytest.mark.parametrize("name,count", [("paper.cfg", None), ("emu-trailer.cfg", 14)])
def test_modes(name, count):
    args = ("--count", str(count)) if count else ()
    js, _ = cli("modes", prob(name), *args)
    with eqtune.load(prob(name)) as p:
        r = p.modes(count)
    same(r, js)
    # the shares of each mode sum to 1 (modes.h)
    for m in r["modes"]:
        assert abs(sum(m["energy_share"].values()) - 1) < 1e-9


@pytest.mark.parametrize("speeds", [None, [160, 250]])
def test_comfort(speeds):
    args = ("--speeds", ",".join(map(str, speeds))) if speeds else ()
    js, _ = cli("comfort", prob("paper-comfort.cfg"), *args)
    with eqtune.load(prob("paper-comfort.cfg")) as p:
        r = p.comfort(speeds)
    same(r, js)
    # the mounts: every unit of the file is elastic; its sag is g/(2 pi f)^2, one stroke a speed
    assert [m["name"] for m in r["mounts"]] == ["eq1", "eq2", "eq3"]
    for m in r["mounts"]:
        sag_mm = 1000 * 9.80665 / (2 * math.pi * m["frequency_Hz"]) ** 2
        assert m["static_deflection_mm"] == pytest.approx(sag_mm, rel=1e-12)
        assert len(m["stroke_mm"]) == len(r["results"]) and (m["stroke_mm"] > 0).all()


# ---- objectives -----------------------------------------------------------------------------

def test_objective_kinds_are_the_librarys_table():
    kinds = eqtune.objective_kinds()
    for k in ("envelope_max", "peak1", "peak2", "weighted", "sperling_max"):
        assert k in kinds and kinds[k]


def test_evaluate_every_kind_against_a_one_row_sweep():
    # a sweep row is the direct evaluation of its vehicle bit for bit (sweep.h); the row's
    # objective column is the problem's optimize.objective
    base = prob("paper-comfort-tune.cfg")
    with eqtune.load(base, {"equipment.eq1.position_m": 6.0}) as p:
        for kind in eqtune.objective_kinds():
            js, _ = cli("sweep", base, "--vary", "eq1.position_m=6",
                        sets=["optimize.objective=" + kind])
            assert js["objective"] == kind
            assert p.evaluate(kind) == js["rows"][0]["objective"], kind


def test_evaluate_envelope_kinds_against_peaks_and_comfort():
    with eqtune.load(prob("paper-comfort-tune.cfg"), {"optimize.weights": [0.25, 2.0]}) as p:
        pk = p.peaks()
        assert p.evaluate("envelope_max") == pk["envelope_max"]
        assert p.evaluate("peak1") == pk["peak1"]["value"]
        assert p.evaluate("peak2") == pk["peak2"]["value"]
        assert p.evaluate("weighted") == pytest.approx(
            0.25 * pk["peak1"]["value"] + 2.0 * pk["peak2"]["value"], rel=1e-15)
        worst = p.comfort()["worst"]
        assert p.evaluate("sperling_max") == worst["sperling_wz"]["value"]
        assert p.evaluate("wb_rms_max") == worst["wb_rms_m_s2"]["value"]
        assert p.evaluate("wk_rms_max") == worst["wk_rms_m_s2"]["value"]


def test_set_is_the_command_line_set():
    with eqtune.load(prob("paper.cfg")) as p:
        before = p.evaluate("envelope_max")
        p.set("equipment.eq1.position_m", 17)
        p.set("excitation.speed_kmh", 250.0)
        js, _ = cli("peaks", prob("paper.cfg"),
                    sets=["equipment.eq1.position_m=17", "excitation.speed_kmh=250"])
        same(p.peaks(), js)
        assert p.evaluate("envelope_max") != before
        assert p.overrides == ["equipment.eq1.position_m=17", "excitation.speed_kmh=250.0"]


# ---- optimisation ---------------------------------------------------------------------------

def test_optimize():
    sets = ["optimize.algorithm.max_evaluations=300"]
    js, _ = cli("optimize", prob("paper-layout.cfg"), sets=sets)
    with eqtune.load(prob("paper-layout.cfg"), overrides_of(sets)) as p:
        same(p.optimize(), js)


def test_optimize_set_by_the_band_edge_is_no_recommendation():
    # envelope_max of emu-trailer-layout lies at its lower band edge: the optimum is the tail
    # of the rigid-body modes; the document says so, with the tuned-absorber estimate of every
    # unit (the search sets frequencies)
    sets = ["optimize.algorithm.max_evaluations=60", "optimize.objective=envelope_max"]
    js, _ = cli("optimize", prob("emu-trailer-layout.cfg"), sets=sets)
    assert js["band_edge"] and js["fixed_point"], "the case must be set by the band edge"
    with eqtune.load(prob("emu-trailer-layout.cfg"), overrides_of(sets)) as p:
        r = p.optimize()
    same(r, js)
    assert r["recommendation"] is False
    # Den Hartog's fixed points from the mass ratio (the estimate's own definition)
    for f in r["fixed_point"].values():
        mu = f["mass_ratio"]
        assert f["frequency_Hz"] == pytest.approx(f["bending_Hz"] / (1 + mu), rel=1e-12)
        assert f["damping_ratio"] == pytest.approx(math.sqrt(3 * mu / (8 * (1 + mu) ** 3)), rel=1e-12)


def test_optimize_threads_give_the_same_result():
    sets = {"optimize.algorithm.max_evaluations": 300}
    with eqtune.load(prob("paper-layout.cfg"), sets) as p:
        a, b = p.optimize(threads=1), p.optimize(threads=2)
    same(a, json.loads(json.dumps(b, default=lambda v: v.tolist())))


@pytest.mark.parametrize("method,limit", [("optimize", None), ("tune", None), ("pareto", None),
                                          ("optimize", "min_bending_frequency_Hz=8.6"),
                                          ("tune", "min_bending_frequency_Hz=8.5")])
def test_robust_search_is_the_commands_on_any_threads(method, limit):
    # a robust problem's threads take the samples of each design (as the command's --threads):
    # the command's document on 1 and on 2 threads; a service limit holds in every case (the
    # laden body bends at 8.555 Hz, the tare one at 9.235 Hz: 8.6 Hz is violated)
    sets = ["optimize.robust=true", "scatter.samples=8", "optimize.algorithm.max_evaluations=40"]
    if limit:
        sets.append("optimize.constraints." + limit)
        js, _ = cli(method, prob("paper-robust.cfg"), "--threads", "1", sets=sets,
                    expect=3 if limit.endswith("8.6") else 0)
        with eqtune.load(prob("paper-robust.cfg"), overrides_of(sets)) as p:
            if limit.endswith("8.6"):
                with pytest.raises(eqtune.Infeasible) as e:
                    p.optimize(threads=2)
                same(json.loads(json.dumps(e.value.result, default=lambda v: v.tolist())), js)
            else:
                same(json.loads(json.dumps(p.tune(threads=2), default=lambda v: v.tolist())), js)
        return
    js, _ = cli(method, prob("paper-robust.cfg"), "--threads", "1", sets=sets)
    assert js["robust"]["samples"] == 8 if method != "pareto" else js["front"][0]["robust"]
    with eqtune.load(prob("paper-robust.cfg"), overrides_of(sets)) as p:
        for threads in (1, 2):
            r = getattr(p, method)(threads=threads)
            same(json.loads(json.dumps(r, default=lambda v: v.tolist())), js)


def test_optimize_infeasible():
    sets = ["optimize.constraints.min_gap_m=30"]
    js, err = cli("optimize", prob("paper-layout.cfg"), sets=sets, expect=3)
    with eqtune.load(prob("paper-layout.cfg"), overrides_of(sets)) as p:
        with pytest.raises(eqtune.Infeasible) as e:
            p.optimize()
    assert isinstance(e.value, eqtune.Error)
    same(e.value.result, js)
    assert "no design satisfies the constraints" in e.value.message


@pytest.mark.parametrize("name", ["paper-tune.cfg", "paper-comfort-tune.cfg"])
def test_tune(name):
    js, _ = cli("tune", prob(name))
    with eqtune.load(prob(name)) as p:
        r = p.tune()
    same(r, js)
    # an independent look at the 5 % band: the vehicle re-read with the frequency at each
    # edge evaluates within the threshold, and 1e-3 of the variable's range (the bisection's
    # resolution) beyond an edge inside the bounds it does not. The threshold: 1.05 times the
    # optimum, for Sperling's Wz (which goes as the weighted acceleration to the power 0.3)
    # 5 % in the acceleration, i.e. 1.05^0.3 times the optimum (docs/comfort.md)
    (target, rg), = r["ranges"].items()
    assert target == "*.frequency_Hz" and rg["low"] < rg["recommended"] < rg["high"]
    lo_bound, hi_bound = 4.0, 14.0  # the variable's bounds in both files
    step = 1e-3 * (hi_bound - lo_bound)
    threshold = r["value"] * 1.05 ** (0.3 if r["objective"] == "sperling_max" else 1.0)
    assert r["tolerance"] == 0.05 and r["threshold"] == threshold
    assert r["tolerance_on"] == ("acceleration" if r["objective"] == "sperling_max" else "objective")
    with eqtune.load(prob(name)) as p:
        def objective_at(f):
            for unit in ("eq1", "eq2", "eq3"):
                p.set("equipment.%s.frequency_Hz" % unit, f)
            return p.evaluate()
        assert objective_at(rg["recommended"]) == r["value"]
        assert objective_at(rg["low"]) <= threshold
        assert objective_at(rg["high"]) <= threshold
        # an edge at the variable's bound: the band reaches it (nothing to check beyond)
        assert rg["low"] == lo_bound or objective_at(rg["low"] - step) > threshold
        assert rg["high"] == hi_bound or objective_at(rg["high"] + step) > threshold
        assert lo_bound < rg["high"] < hi_bound  # both files: a band that ends inside


@pytest.mark.parametrize("args,sets", [
    (("--tolerance", "2"), ()),
    ((), ('optimize.variables=({target="*.frequency_Hz"; min=5.4; max=5.45;})',))])
def test_tune_tolerance_and_notes(args, sets):
    js, _ = cli("tune", prob("paper-tune.cfg"), *args, sets=sets)
    pct = float(args[1]) if args else 5.0
    with eqtune.load(prob("paper-tune.cfg"), overrides_of(sets)) as p:
        r = p.tune(tolerance_pct=pct)
    same(r, js)
    assert r["tolerance"] == pct / 100 and r["threshold"] == r["value"] * (1 + pct / 100)
    if sets:  # the optimum at the lower bound, the range up to the upper one
        rg = r["ranges"]["*.frequency_Hz"]
        assert rg["recommended_at_bound"] == "lower" and rg["high_at_bound"] and len(r["notes"]) == 2


def test_tune_bad_tolerance_is_bad_input():
    with eqtune.load(prob("paper-tune.cfg")) as p:
        for bad in (0, -1, 101, float("nan"), "5"):
            with pytest.raises(eqtune.BadInput, match="tolerance_pct"):
                p.tune(tolerance_pct=bad)


def test_tune_infeasible():
    js, _ = cli("tune", prob("emu-trailer-layout.cfg"), expect=3)
    with eqtune.load(prob("emu-trailer-layout.cfg")) as p:
        with pytest.raises(eqtune.Infeasible) as e:
            p.tune()
    same(e.value.result, js)


def test_pareto():
    sets = ["optimize.algorithm.max_evaluations=150"]
    js, _ = cli("pareto", prob("paper-pareto.cfg"), sets=sets)
    with eqtune.load(prob("paper-pareto.cfg"), overrides_of(sets)) as p:
        r = p.pareto()
    same(r, js)
    # the front is non-dominated (an independent check of the archive)
    f = [(q["peak1"], q["peak2"]) for q in r["front"]]
    for a in f:
        assert not any(b[0] <= a[0] and b[1] <= a[1] and b != a for b in f)


def test_pareto_chosen_design_and_its_whatif():
    sets = ["optimize.algorithm.max_evaluations=150"]
    js, _ = cli("pareto", prob("paper-pareto.cfg"), "--design", "2", sets=sets)
    with eqtune.load(prob("paper-pareto.cfg"), overrides_of(sets)) as p:
        r = p.pareto(design=2)
        with pytest.raises(eqtune.BadInput, match="design"):
            p.pareto(design=len(r["front"]) + 1)
    same(r, js)
    assert r["chosen"] == 2 and r["front"][1]["shown"] and r["front"][r["knee"] - 1]["knee"]
    # the whatif command evaluates design 2 itself: its peaks are the front's values
    argv = r["whatif"].split()[2:]
    after, _ = cli("whatif", argv[0], *argv[1:])
    assert after["after"]["peak1"]["value"] == r["front"][1]["peak1"]
    assert after["after"]["peak2"]["value"] == r["front"][1]["peak2"]


# ---- operating cases and scatter -----------------------------------------------------------

ROBUST_COMFORT_SECTIONS = """
cases = (
  { name = "tare"; },
  { name = "laden"; set = [ "body.mass_kg=36000" ]; weight = 2.0; }
);
scatter = {
  samples = 8;
  seed = 3;
  statistic = "mean+2std";
  parameters = (
    { target = "*.frequency_Hz"; distribution = "normal"; relative = 0.08; },
    { target = "body.mass_kg"; distribution = "uniform"; relative = 0.05; }
  );
};
"""


@pytest.fixture
def robust_comfort(tmp_path):
    """paper-comfort-tune.cfg (a track, three speeds, sperling_max optimised) with two cases
    and a scatter of the mount frequencies and the body mass."""
    path = tmp_path / "robust-comfort.cfg"
    with open(prob("paper-comfort-tune.cfg")) as f:
        path.write_text(f.read() + ROBUST_COMFORT_SECTIONS)
    return str(path)


def test_robust(robust_comfort):
    for path in (prob("paper-robust.cfg"), robust_comfort):
        js, _ = cli("robust", path)
        with eqtune.load(path) as p:
            r = p.robust()
        same(r, js)
        assert r["samples"] > 0 and len(r["cases"]) == 2
    assert "sperling_max" in r["cases"][0]["nominal"] and r["objective"] == "sperling_max"


def test_robust_samples_are_peaks_with_their_values():
    """Each sample is the design with its case's set and its scattered values: peaks() of that
    problem gives its numbers; the quantiles are NumPy's on the samples."""
    with eqtune.load(prob("paper-robust.cfg")) as p:
        r = p.robust()
    for c in r["cases"]:
        for i in (0, len(c["samples"]) - 1):
            s = c["samples"][i]
            sets = dict(overrides_of(c["set"]), **s["values"])
            with eqtune.load(prob("paper-robust.cfg"), sets) as q:
                pk = q.peaks()
            assert s["envelope_max"] == pk["envelope_max"]
            assert s["peak1"] == pk["peak1"]["value"] and s["peak2"] == pk["peak2"]["value"]
        for kind, q in c["quantiles"].items():
            x = np.array([s[kind] for s in c["samples"]])
            assert q == {"min": np.min(x), "p05": np.quantile(x, 0.05), "p50": np.quantile(x, 0.5),
                         "p95": np.quantile(x, 0.95), "max": np.max(x), "mean": np.mean(x),
                         "std": np.std(x, ddof=1)}, kind


def test_robust_threads_give_the_same_result():
    with eqtune.load(prob("paper-robust.cfg")) as p:
        one = p.robust()
        same(p.robust(threads=2), json.loads(json.dumps(one)))
        with pytest.raises(eqtune.BadInput, match="threads"):
            p.robust(threads=-1)


@pytest.mark.parametrize("name", ["paper.cfg", "paper-comfort-tune.cfg"])
def test_robust_without_cases_or_scatter_is_the_nominal_design(name):
    js, _ = cli("robust", prob(name))
    with eqtune.load(prob(name)) as p:
        r = p.robust()
        pk = p.peaks()
        same(r, js)
        assert r["samples"] == 0 and len(r["cases"]) == 1
        c = r["cases"][0]
        assert c["name"] == "nominal" and c["set"] == [] and c["weight"] == 1.0
        assert c["quantiles"] == {} and c["sensitivity"] == [] and c["samples"] == []
        assert c["robust"] == c["nominal"]
        assert c["nominal"]["envelope_max"] == pk["envelope_max"]
        assert c["nominal"]["peak1"] == pk["peak1"]["value"]
        assert c["nominal"]["peak2"] == pk["peak2"]["value"]
        for kind, v in c["nominal"].items():
            assert v == p.evaluate(kind), kind
        assert r["value"] == p.evaluate(r["objective"])
    assert ("sperling_max" in c["nominal"]) == (name == "paper-comfort-tune.cfg")


# ---- sweeps ---------------------------------------------------------------------------------

def _sweep_against_json(r, js, objective=None):
    rows = js["rows"]
    assert js["variables"] == list(r)[:len(js["variables"])]
    for a, target in enumerate(js["variables"]):
        assert r[target].tolist() == [row["values"][a] for row in rows]
    assert r["envelope_max"].tolist() == [row["envelope_max"] for row in rows]
    for k in ("peak1", "peak2"):
        for col, key in ((k + "_frequency_Hz", "frequency_Hz"), (k, "value"),
                         (k + "_position_m", "position_m")):
            want = [row[k][key] if row[k] else math.nan for row in rows]
            np.testing.assert_array_equal(r[col], want)
    assert r["feasible"].tolist() == [row["feasible"] for row in rows]
    if objective:
        assert r["objective"].tolist() == [row["objective"] for row in rows]
    else:
        assert "objective" not in r


def test_sweep_two_axes():
    js, _ = cli("sweep", prob("paper.cfg"), "--vary", "eq1.position_m=13.5:20.5:1.75",
                "--vary", "*.frequency_Hz=6,8,10")
    with eqtune.load(prob("paper.cfg")) as p:
        r = p.sweep({"eq1.position_m": "13.5:20.5:1.75", "*.frequency_Hz": [6, 8, 10]}, threads=2)
    assert len(r["envelope_max"]) == 15
    _sweep_against_json(r, js)


def test_sweep_with_constraints_and_objective():
    js, _ = cli("sweep", prob("paper-layout.cfg"), "--vary", "eq1.position_m=2:20:3",
                sets=["optimize.objective=peak2"])
    assert js["objective"] == "peak2"
    with eqtune.load(prob("paper-layout.cfg"), {"optimize.objective": "peak2"}) as p:
        r = p.sweep({"eq1.position_m": np.arange(2.0, 21.0, 3.0)})
    # the layout rules make some of these positions infeasible, not all
    assert r["feasible"].any() and not r["feasible"].all()
    assert not np.array_equal(r["objective"], r["envelope_max"])
    _sweep_against_json(r, js, "peak2")


# ---- errors ---------------------------------------------------------------------------------

BAD = os.path.join(SRC, "tests", "data", "bad")


@pytest.mark.parametrize("name", sorted(f for f in os.listdir(BAD) if f.endswith(".cfg"))[:12])
def test_bad_file_is_bad_input_with_the_commands_message(name):
    _, err = cli("peaks", os.path.join(BAD, name), expect=2)
    with pytest.raises(eqtune.BadInput) as e:
        eqtune.load(os.path.join(BAD, name))
    assert "eqtune: error: " + e.value.message == err.strip()


def test_bad_override_is_bad_input_and_set_keeps_the_problem():
    _, err = cli("peaks", prob("paper.cfg"), sets=["equipment.eq1.mass_kg=-5"], expect=2)
    with pytest.raises(eqtune.BadInput) as e:
        eqtune.load(prob("paper.cfg"), {"equipment.eq1.mass_kg": -5})
    assert "eqtune: error: " + e.value.message == err.strip()
    with eqtune.load(prob("paper.cfg")) as p:
        before = p.peaks()
        with pytest.raises(eqtune.BadInput):
            p.set("equipment.eq1.mass_kg", -5)
        assert p.overrides == []
        assert p.peaks() == before


def test_missing_file_is_bad_input():
    with pytest.raises(eqtune.BadInput, match="no-such-file.cfg"):
        eqtune.load("/nonexistent/no-such-file.cfg")


@pytest.mark.parametrize("call", [
    lambda p: p.frf([30.0], [5.0]),           # off the 25 m body
    lambda p: p.frf([1.0], [float("nan")]),
    lambda p: p.envelope([0.0]),
    lambda p: p.evaluate("no_such_kind"),
    lambda p: p.modes(0),
    lambda p: p.sweep({"eq9.position_m": [1, 2]}),
    lambda p: p.optimize(),                   # paper.cfg has no optimize.variables
    lambda p: p.comfort(),                    # nor a track section
    lambda p: p.robust(threads=1.5),
])
def test_bad_arguments_are_bad_input(call):
    with eqtune.load(prob("paper.cfg")) as p:
        with pytest.raises(eqtune.BadInput) as e:
            call(p)
        assert e.value.message
        p.peaks()  # still usable


def test_tune_without_an_elastic_unit_is_bad_input():
    rigid = ["equipment.%s.mount=rigid" % n for n in ("eq1", "eq2", "eq3")]
    _, err = cli("tune", prob("paper.cfg"), sets=rigid, expect=2)
    with eqtune.load(prob("paper.cfg"), overrides_of(rigid)) as p:
        with pytest.raises(eqtune.BadInput) as e:
            p.tune()
    assert "eqtune: error: " + e.value.message == err.strip()


def test_closed_problem_is_an_error():
    p = eqtune.load(prob("paper.cfg"))
    p.close()
    p.close()
    with pytest.raises(eqtune.Error, match="closed"):
        p.peaks()


def test_error_classes():
    assert issubclass(eqtune.BadInput, eqtune.Error)
    assert issubclass(eqtune.Infeasible, eqtune.Error)
    assert issubclass(eqtune.Interrupted, eqtune.Error)
    assert issubclass(eqtune.Interrupted, KeyboardInterrupt)


# ---- Ctrl-C, threads, freeing ----------------------------------------------------------------

LONG = {"optimize.algorithm.max_evaluations": 1000000}


def _sigint_after(seconds):
    t = threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGINT))
    t.start()
    return t


@pytest.mark.parametrize("method", ["optimize", "tune", "pareto"])
def test_sigint_stops_a_long_search_and_the_process_stays_usable(method):
    name = {"optimize": "paper-layout.cfg", "tune": "paper-tune.cfg",
            "pareto": "paper-pareto.cfg"}[method]
    with eqtune.load(prob(name), LONG) as p:
        timer = _sigint_after(0.5)
        t0 = time.monotonic()
        with pytest.raises(eqtune.Interrupted) as e:
            getattr(p, method)()
        elapsed = time.monotonic() - t0
        timer.join()
        assert elapsed < 30, elapsed
        assert e.value.result["interrupted"] is True
        assert e.value.result["evaluations"] > 0
        # the process and the problem still work, and the next search is not interrupted
        assert p.evaluate("envelope_max") > 0
        p.set("optimize.algorithm.max_evaluations", 100)
        assert getattr(p, method)()["interrupted"] is False


def test_sigint_stops_a_sweep():
    with eqtune.load(prob("paper.cfg")) as p:
        timer = _sigint_after(0.5)
        with pytest.raises(eqtune.Interrupted) as e:
            p.sweep({"eq1.position_m": "1:24:0.01"})
        timer.join()
        done = len(e.value.result["envelope_max"])
        assert 0 < done < 2301
        assert p.sweep({"eq1.position_m": [3, 4]})["envelope_max"].size == 2


def _longest_pause(call):
    """Run call() on a second thread while this thread runs Python code, stamping the time
    at every turn of its loop. Returns (the longest time between two stamps, the call's
    duration). A C call that keeps the GIL stops this thread for the whole call; one that
    releases it stops it only while the operating system runs something else, which on a
    loaded machine is much shorter than a long call (the measure needs no free processor)."""
    box = {}

    def run():
        t0 = time.perf_counter()
        box["value"] = call()
        box["duration"] = time.perf_counter() - t0

    t = threading.Thread(target=run)
    stamps = [time.perf_counter()]
    t.start()
    while t.is_alive():
        stamps.append(time.perf_counter())
    t.join()
    stamps.append(time.perf_counter())
    return max(b - a for a, b in zip(stamps, stamps[1:])), box["duration"], box["value"]


def test_the_pause_measure_sees_a_held_gil():
    # the measure of the next test on a C call that keeps the GIL (ctypes.PyDLL does)
    import ctypes
    libc = ctypes.PyDLL(None)
    pause, duration, _ = _longest_pause(lambda: libc.usleep(300000))
    assert pause > 0.5 * duration, (pause, duration)


def test_two_threads_evaluate_at_once():
    """The GIL is released during evaluate(): Python code runs on one thread while another
    is inside a long evaluate (a grid scan of 22 001 frequencies), and two threads
    evaluating at once get the right values; the speed-up over one thread is printed (it
    depends on the machine's load, the GIL measure does not)."""
    long_scan = {"analysis.scan": "grid", "analysis.step_Hz": 0.001}
    with eqtune.load(prob("paper.cfg"), long_scan) as p:
        expected = p.evaluate("envelope_max")
        pause, duration, value = _longest_pause(lambda: p.evaluate("envelope_max"))
        print("longest pause of the Python thread %.3f s during a %.3f s evaluate" % (pause, duration))
        assert value == expected
        assert pause < 0.25 * duration, (pause, duration)
    n = 40
    with eqtune.load(prob("paper.cfg")) as p:
        expected = p.evaluate("envelope_max")
        values = []
        t0 = time.perf_counter()
        for _ in range(2 * n):
            values.append(p.evaluate("envelope_max"))
        serial = time.perf_counter() - t0

        def work():
            for _ in range(n):
                values.append(p.evaluate("envelope_max"))
        ts = [threading.Thread(target=work) for _ in range(2)]
        t0 = time.perf_counter()
        for t in ts:
            t.start()
        for t in ts:
            t.join()
        parallel = time.perf_counter() - t0
    print("%d evaluations: %.3f s on one thread, %.3f s on two" % (2 * n, serial, parallel))
    assert len(values) == 4 * n and all(v == expected for v in values)


def test_objects_are_freed_by_close_and_by_the_collector():
    import weakref
    p = eqtune.load(prob("paper.cfg"))
    r = weakref.ref(p)
    del p
    gc.collect()
    assert r() is None
    with eqtune.load(prob("paper.cfg")) as p:
        pass
    assert p._ptr is None


def test_cmake_install_puts_it_where_python3_finds_it(tmp_path):
    # installed under a temporary prefix, the package imports from there (no build tree on
    # the path; the extension finds libeqtune.so.1 through its RUNPATH) and computes the same
    build = os.environ["EQTUNE_BUILD_DIR"]
    subprocess.run(["cmake", "--install", build, "--prefix", str(tmp_path)], check=True,
                   capture_output=True)
    site = tmp_path / os.environ["EQTUNE_PYTHON_INSTALL_DIR"]
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "LD_LIBRARY_PATH")}
    env["PYTHONPATH"] = str(site)
    code = ("import eqtune, sys; p = eqtune.load(sys.argv[1]); "
            "print(eqtune.__file__); print(repr(p.evaluate('envelope_max')))")
    r = subprocess.run([sys.executable, "-c", code, prob("paper.cfg")], env=env, cwd=str(tmp_path),
                       capture_output=True, text=True, check=True)
    where, value = r.stdout.split()
    assert where.startswith(str(site))
    with eqtune.load(prob("paper.cfg")) as p:
        assert float(value) == p.evaluate("envelope_max")
    # with the configured prefix, that directory is on Debian's python3 path
    default = os.path.join(os.environ["EQTUNE_INSTALL_PREFIX"], os.environ["EQTUNE_PYTHON_INSTALL_DIR"])
    r = subprocess.run([sys.executable, "-c", "import sys; print(chr(10).join(sys.path))"],
                       env=env, capture_output=True, text=True, check=True)
    assert default in r.stdout.split("\n"), (default, r.stdout)


def test_the_example_runs(tmp_path):
    # examples/python/paper_study.py: tune, sweep, plot to a file
    out = tmp_path / "envelopes.png"
    r = subprocess.run([sys.executable, os.path.join(SRC, "examples", "python", "paper_study.py"),
                        str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert out.stat().st_size > 10000
    assert "tuned: 5.355 Hz" in r.stdout


# ---- a vehicle built in Python ------------------------------------------------------------------

def paper_vehicle():
    """Table 2 as in problems/paper.cfg, field by field."""
    units = [("eq1", 1000.0, 15.0), ("eq2", 5000.0, 12.5), ("eq3", 1000.0, 10.0)]
    return eqtune.Vehicle(
        body=eqtune.Body(25.0, 30000.0, 3.96e9, eqtune.Damping("loss_factor", 0.015)),
        bogies=eqtune.Bogies([21.5, 3.5], 2200.0, 1.25, eqtune.Suspension(2.0e6, 2.0e4),
                             eqtune.Suspension(2.6e5, 2.0e4)),
        equipment=[eqtune.Equipment(n, m, x, 2.0, "elastic", 8.0, 0.06) for n, m, x in units])


def test_build_gives_the_problem_file():
    with eqtune.build(paper_vehicle()) as built, eqtune.load(prob("paper.cfg")) as p:
        assert built.peaks() == p.peaks()
        same(built.modes(), json.loads(json.dumps(p.modes(), default=lambda a: a.tolist())))
    v = paper_vehicle()
    v.excitation = eqtune.Excitation(speed_kmh=300.0)
    layout = {"variables": [{"target": "eq1.position_m", "min": 13.5, "max": 20.5}],
              "constraints": {"min_gap_m": 0.5, "keep_out_m": [[0.0, 1.0], [24.0, 25.0]]},
              "algorithm": {"max_evaluations": 60}}
    with eqtune.build(v, optimize=layout) as built:
        js, _ = cli("optimize", prob("paper-300kmh.cfg"), sets=[
            'optimize.variables=({target="eq1.position_m"; min=13.5; max=20.5;})',
            "optimize.constraints.min_gap_m=0.5", "optimize.constraints.keep_out_m=([0,1],[24,25])",
            "optimize.algorithm.max_evaluations=60"])
        same(built.optimize(), js)


def test_build_with_mounts_by_stiffness():
    # k = m (2 pi f)^2 and c = 2 zeta sqrt(k m) stated instead of f and zeta: the same modes as
    # paper.cfg to rounding, and the mounts of a search say which form each unit states
    v = paper_vehicle()
    for e in v.equipment:
        e.stiffness_N_m = e.mass_kg * (2 * math.pi * e.frequency_Hz) ** 2
        e.damping_Ns_m = 2 * e.damping_ratio * math.sqrt(e.stiffness_N_m * e.mass_kg)
        e.frequency_Hz = e.damping_ratio = None
    opt = {"variables": [{"target": "eq1.position_m", "min": 13.5, "max": 20.5}],
           "algorithm": {"max_evaluations": 30}}
    with eqtune.build(v, optimize=opt) as built, eqtune.load(prob("paper.cfg")) as p:
        np.testing.assert_allclose(built.modes()["frequencies_Hz"], p.modes()["frequencies_Hz"],
                                   rtol=1e-12)
        m = built.optimize()["mounts"]
    assert [x["unit"] for x in m] == ["eq1", "eq2", "eq3"]
    assert all(x["before"]["stated"] == x["after"]["stated"] == "stiffness_N_m" for x in m)
    assert m[0]["after"]["frequency_Hz"] == pytest.approx(8.0, rel=1e-14)


def test_build_bad_vehicle_names_the_line_and_removes_its_file():
    v = paper_vehicle()
    v.equipment[1].mass_kg = -5.0
    with pytest.raises(eqtune.BadInput) as e:
        eqtune.build(v)
    path, line = e.value.message.split(":")[:2]
    assert line == "6" and "equipment.eq2.mass_kg: found -5" in e.value.message
    assert not os.path.exists(path)
    p = eqtune.build(paper_vehicle())
    path = p.path
    assert os.path.exists(path) and "eq3" in p.text
    p.set("equipment.eq1.position_m", 17)  # set() reads the file again
    del p
    gc.collect()
    assert not os.path.exists(path)


def test_the_library_writes_nothing(capfd):
    # not to stdout nor stderr, at the file-descriptor level (the command's notes and progress
    # are the command's)
    with eqtune.load(prob("paper-layout.cfg"), {"optimize.algorithm.max_evaluations": 40}) as p:
        p.peaks()
        p.modes(12)
        p.optimize()
        with pytest.raises(eqtune.BadInput):
            p.set("equipment.eq1.mass_kg", -1)
    out, err = capfd.readouterr()
    assert out == "" and err == ""
