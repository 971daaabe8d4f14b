"""Tests of turgor.trace and turgor.fold_moment (also as Cell methods): the folds of the
symmetric cell at Θ = π/2, equality with `turgor trace` / `turgor solve --fold-moment`, the
stability count, argument checks, the GIL released and Ctrl-C."""

import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import turgor

ROOT = pathlib.Path(__file__).resolve().parents[3]
CLI = os.environ.get("TURGOR_CLI", str(ROOT / "target" / "debug" / "turgor"))
needs_cli = pytest.mark.skipif(not os.path.exists(CLI), reason="the turgor binary is built by `cargo test`")

# The default symmetric cell of the CLI (𝒜 = 0.5, ℬ = 1e-4) at Θ = π/2, 𝒫 = 1e-6.
CELL = turgor.Cell.symmetric(0.5, 1e-4, math.pi / 2)
# Measured with `turgor solve --fold-moment` (reported from the bisected mesh; `--tol 1e-8`
# agrees to 1e-13).
FOLD = {"paper": 3.762114451338676e-3, "consistent": 3.6128526688108e-3}
COLUMNS = ["pressure", "moment", "phi", "kappa_eff_hat", "area_hat", "w_hat", "t_hat", "strain_max", "error_estimate"]


def cli_trace(*args: str) -> dict:
    out = subprocess.run([CLI, "trace", "--format", "json", "--quiet", *args], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


@pytest.mark.parametrize("closure", ["paper", "consistent"])
def test_trace_finds_the_moment_fold(closure):
    t = turgor.trace(CELL, "moment", 1e-6, max_folds=1, closure=closure)
    assert t["vary"] == "moment" and t["complete"] and t["stop"] == "1 fold(s) (the budget)"
    n = len(t["arclength"])
    assert n >= 4
    for key in COLUMNS + ["arclength", "unstable_directions", "p", "mu", "w", "nodes"]:
        assert isinstance(t[key], np.ndarray) and t[key].dtype == np.float64 and t[key].shape == (n,), key
    assert "b_eff_hat" not in t  # the moduli are infinite at folds
    assert len(t["fold"]) == len(t["warnings"]) == n
    [fold] = t["folds"]
    assert fold["kind"] == "max" and not fold["past_contact"] and fold["warnings"] == []
    assert fold["index"] == fold["point"]
    i = fold["index"]
    assert fold["load_hat"] == pytest.approx(FOLD[closure], rel=1e-9, abs=0)
    assert t["moment"][i] == fold["load_hat"]
    assert t["moment"][i] == t["moment"].max()  # a maximum of the load along the branch
    assert [k for k, f in enumerate(t["fold"]) if f is not None] == [i] and t["fold"][i] == "max"
    assert np.all(t["pressure"] == 1e-6) and t["moment"][0] == 0.0
    assert np.all(np.diff(t["arclength"]) > 0)
    assert i == n - 2  # max_folds=1: the state past the fold ends the trace
    # The Cell method is the same function.
    m = CELL.trace("moment", 1e-6, max_folds=1, closure=closure)
    assert m["folds"] == t["folds"] and np.array_equal(m["phi"], t["phi"])


def test_the_consistent_trace_loses_stability_at_the_fold():
    t = CELL.trace("moment", 1e-6, max_folds=1, closure="consistent")
    assert t["stability_note"] is None
    i = t["folds"][0]["index"]
    u = t["unstable_directions"]
    assert np.all(u[: i + 1] == 0), u
    assert np.all(u[i + 1 :] == 1), u
    assert len(u[i + 1 :]) >= 1


def test_the_papers_closure_has_no_stability_count():
    t = CELL.trace("moment", 1e-6, max_folds=1)
    assert np.all(np.isnan(t["unstable_directions"]))
    assert "no energy" in t["stability_note"]


@needs_cli
@pytest.mark.parametrize("closure", ["paper", "consistent"])
def test_trace_equals_the_cli(closure):
    ref = cli_trace("--vary", "moment", "--theta", "pi/2", "--pressure", "1e-6", "--max-folds", "1", "--closure", closure)
    t = turgor.trace(CELL, "moment", 1e-6, max_folds=1, closure=closure)
    assert t["folds"][0]["load_hat"] == pytest.approx(ref["folds"][0]["load_hat"], rel=1e-9, abs=0)
    assert [dict(f, index=f["point"]) for f in ref["folds"]] == t["folds"]
    assert len(ref["points"]) == len(t["arclength"])
    for key in COLUMNS + ["arclength"]:
        np.testing.assert_allclose(t[key], [p[key] for p in ref["points"]], rtol=1e-12, atol=1e-300, err_msg=key)
    assert t["fold"] == [p["fold"] for p in ref["points"]]
    assert [None if math.isnan(u) else int(u) for u in t["unstable_directions"]] == [p["unstable_directions"] for p in ref["points"]]
    assert t["warnings"] == [p["warnings"] for p in ref["points"]]
    for key in ["stop", "complete", "stability_note", "vary"]:
        assert t[key] == ref[key], key


@needs_cli
def test_a_pressure_trace_equals_the_cli():
    # A loaded cell at μ̂ = 9.19e-3 traced down in the pressure to 𝒫 = 0 (the range's bound).
    mu_hat = 9.185684510542198e-3
    ref = cli_trace("--vary", "pressure", "--theta", "pi/2", "--pressure", "0.01", "--moment", repr(mu_hat),
                    "--direction", "down", "--closure", "consistent")
    t = CELL.trace("pressure", 0.01, mu_hat * 0.5, direction=-1, closure="consistent")
    assert t["vary"] == "pressure" and t["complete"] and t["folds"] == []
    assert t["pressure"][0] == 0.01 and t["pressure"][-1] == 0.0
    np.testing.assert_allclose(t["moment"], mu_hat, rtol=1e-15)
    assert len(ref["points"]) == len(t["arclength"])
    for key in COLUMNS + ["arclength"]:
        np.testing.assert_allclose(t[key], [p[key] for p in ref["points"]], rtol=1e-12, atol=1e-300, err_msg=key)
    assert np.all(t["unstable_directions"] == 0)
    assert t["stop"] == ref["stop"]


@pytest.mark.parametrize("closure", ["paper", "consistent"])
def test_fold_moment(closure):
    m = turgor.fold_moment(CELL, 1e-6, closure=closure)
    assert isinstance(m, float)
    assert m == pytest.approx(FOLD[closure], rel=1e-9, abs=0)
    assert CELL.fold_moment(1e-6, closure=closure) == m
    d = CELL.fold_moment(1e-6, closure=closure, details=True)
    assert d["fold_moment_hat"] == m and d["fold_moment_note"] is None and d["fold_warnings"] == []
    assert d["fold_state"]["moment"] == m and d["fold_state"]["pressure"] == 1e-6
    assert d["fold_state"]["phi"] > 0
    # The trace's fold is the same state.
    t = CELL.trace("moment", 1e-6, max_folds=1, closure=closure)
    assert t["folds"][0]["load_hat"] == m


@needs_cli
@pytest.mark.parametrize("closure", ["paper", "consistent"])
def test_fold_moment_equals_the_cli(closure):
    out = subprocess.run([CLI, "solve", "--format", "json", "--fold-moment", "--theta", "pi/2", "--pressure", "1e-6",
                          "--closure", closure], check=True, capture_output=True, text=True)
    ref = json.loads(out.stdout)
    assert turgor.fold_moment(CELL, 1e-6, closure=closure) == pytest.approx(ref["fold_moment_hat"], rel=1e-9, abs=0)


def test_no_fold_up_to_the_bound_is_none_with_a_note():
    # At 𝒫 = 1.5 the moment branch reaches μ̂ = 1 (the search bound) without folding.
    assert turgor.fold_moment(CELL, 1.5) is None
    d = turgor.fold_moment(CELL, 1.5, details=True)
    assert d["fold_moment_hat"] is None and d["fold_state"] is None and d["fold_warnings"] == []
    assert d["fold_moment_note"].startswith("no fold up to μ̂ = 1")


def test_the_cells_model_is_used_unless_overridden(tmp_path):
    src = (ROOT / "examples" / "actuator.toml").read_text()
    path = tmp_path / "consistent.toml"
    path.write_text(src + '\n[model]\nclosure = "consistent"\n')
    cell = turgor.Cell.from_config(path)
    assert cell.closure == "consistent"
    t = cell.trace("moment", 5e3, max_points=3)
    assert t["stability_note"] is None and t["unstable_directions"][0] == 0
    t = cell.trace("moment", 5e3, max_points=3, closure="paper")
    assert "no energy" in t["stability_note"]


def test_bad_arguments_raise_value_error_naming_the_parameter():
    cases = [
        (dict(vary="twist"), "vary"),
        (dict(direction=0), "direction"),
        (dict(direction=2.0), "direction"),
        (dict(max_points=1), "max_points"),
        (dict(max_points=-5), "max_points"),
        (dict(max_points=10**6), "max_points"),
        (dict(max_folds=0), "max_folds"),
        (dict(max_folds=-1), "max_folds"),
        (dict(range=(1.0, -1.0)), "range"),
        (dict(range=(0.0, math.inf)), "range"),
        (dict(range=(0.01, 1.0)), "range"),  # the start (μ̂ = 0) lies outside
        (dict(vary="pressure", range=(-1.0, 1.0)), "range"),
        (dict(pressure=-1e-6), "pressure"),
        (dict(pressure=math.nan), "pressure"),
        (dict(moment=math.inf), "moment"),
        (dict(closure="exact"), "closure"),
        (dict(natural="bent"), "natural"),
        (dict(tol=0.0), "tol"),
        (dict(order=5), "order"),
    ]
    for kwargs, name in cases:
        args = dict(vary="moment", pressure=1e-6) | kwargs
        with pytest.raises(ValueError, match=name):
            CELL.trace(**args)
    with pytest.raises(ValueError, match="pressure"):
        turgor.fold_moment(CELL, -1.0)
    with pytest.raises(ValueError, match="closure"):
        turgor.fold_moment(CELL, 1e-6, closure="exact")
    with pytest.raises(ValueError, match="error_tol"):
        CELL.fold_moment(1e-6, error_tol=-1.0)


def test_an_unreachable_start_is_a_convergence_error():
    with pytest.raises(turgor.ConvergenceError):
        CELL.trace("moment", 3.0)  # the cell inflates without bound below 𝒫 = 3


def test_the_gil_is_released_during_a_trace():
    cell = turgor.Cell.symmetric(0.5, 1e-7, 0.7)
    done = threading.Event()

    def run():
        cell.trace("moment", 0.1, max_folds=1, error_tol=1e-11, closure="consistent")
        done.set()

    worker = threading.Thread(target=run)
    t0 = time.perf_counter()
    worker.start()
    ticks, last, worst = 0, time.perf_counter(), 0.0
    while not done.is_set():
        now = time.perf_counter()
        worst, last = max(worst, now - last), now
        ticks += 1
        time.sleep(0.001)
    worker.join()
    took = time.perf_counter() - t0
    # A trace holding the GIL would stall this loop for its whole duration.
    assert took > 0.2, f"the trace took only {took:.2f} s: too short to tell"
    assert worst < max(0.1, took / 3), f"the main thread stalled {worst:.2f} s of {took:.2f} s"


def test_ctrl_c_interrupts_a_long_trace_promptly():
    # A tight-target trace through three folds (about a minute: 2 s of continuation, then
    # each state's error estimate); SIGINT must raise KeyboardInterrupt within a fraction of
    # a second in either phase (see test_turgor.py's sweep test for the handler).
    script = (
        "import signal, sys, time, turgor\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "cell = turgor.Cell.symmetric(0.5, 1e-7, 0.7)\n"
        "print('start', flush=True)\n"
        "try:\n"
        "    turgor.trace(cell, 'moment', 0.1, max_points=100000, error_tol=1e-11, closure='consistent')\n"
        "    print('finished', flush=True)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
    )
    for delay in [0.5, 4.0]:
        proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
        assert proc.stdout.readline().strip() == "start"
        time.sleep(delay)
        sent = time.perf_counter()
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=120)
        waited = time.perf_counter() - sent
        assert out.strip() == "interrupted", out
        assert waited < 5.0, f"{waited:.1f} s after SIGINT (sent {delay} s after the start)"
