"""Tests of the Python package: equality with the Rust command line, numpy types, errors,
the GIL released during sweeps, and the example script."""

import copy
import json
import math
import os
import pathlib
import pickle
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


def cli_json(*args: str) -> dict:
    out = subprocess.run([CLI, "solve", "--format", "json", *args], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


@pytest.mark.skipif(not os.path.exists(CLI), reason="the turgor binary is built by `cargo test`")
@pytest.mark.parametrize(
    "theta,pressure,moment",
    [("pi/4", 0.1, 0.0), ("0", 1e-3, 0.0), ("pi/2", 0.0, 0.0), ("3pi/8", 0.05, 1e-3)],
)
def test_symmetric_results_equal_the_cli_to_the_last_digit(theta, pressure, moment):
    ref = cli_json("--theta", theta, "--pressure", str(pressure), "--moment", str(moment), "--aspect", "0.5", "--bending", "1e-4")
    t = {"pi/4": math.pi / 4, "0": 0.0, "pi/2": math.pi / 2, "3pi/8": 3 * math.pi / 8}[theta]
    eq = turgor.solve(turgor.Cell.symmetric(0.5, 1e-4, t), pressure, moment * 0.5)
    got = eq.as_dict()
    for key in ["phi", "t_hat", "w_hat", "area_hat", "strain_max", "kappa_eff_hat", "error_estimate", "pressure", "moment"]:
        assert got[key] == ref[key], key
    assert (eq.b_eff_hat is None) == ("b_eff_hat" not in ref)
    if eq.b_eff_hat is not None:
        assert eq.b_eff_hat == ref["b_eff_hat"]


@pytest.mark.skipif(not os.path.exists(CLI), reason="the turgor binary is built by `cargo test`")
def test_config_cell_equals_the_cli():
    path = ROOT / "examples" / "actuator.toml"
    ref = cli_json("--config", str(path))
    eq = turgor.solve(turgor.Cell.from_config(path), 5e3)
    for key in ["phi", "w", "t", "kappa_eff", "b_eff", "area", "w_hat", "kappa_eff_hat"]:
        assert getattr(eq, key) == ref[key], key


def test_sweep_returns_float64_arrays():
    cell = turgor.Cell.symmetric(0.5, 1e-4, np.pi / 8)
    pressures = np.logspace(-4, -1, 7)
    d = turgor.sweep(cell, pressures)
    for key in ["pressure", "phi", "t_hat", "w_hat", "area_hat", "strain_max", "kappa_eff_hat", "b_eff_hat", "error_estimate"]:
        assert isinstance(d[key], np.ndarray), key
        assert d[key].dtype == np.float64 and d[key].shape == (7,), key
    np.testing.assert_array_equal(d["pressure"], pressures)
    # A sweep equals independent solves (same continuation targets → same numbers to 1e-9).
    single = turgor.solve(cell, pressures[3])
    assert abs(d["w_hat"][3] / single.w_hat - 1) < 1e-9
    # Lists work too; b_eff_hat is absent at non-zero moment.
    d = turgor.sweep(cell, [0.0, 0.01], moment=1e-4)
    assert "b_eff_hat" not in d and d["phi"][1] > 0


def test_looser_error_target_is_met_and_honest():
    cell = turgor.Cell.symmetric(0.5, 1e-4, math.pi / 4)
    pressures = np.logspace(-4, 0, 9)
    fast = turgor.sweep(cell, pressures, tol=1e-4, error_tol=3e-7)
    ref = turgor.sweep(cell, pressures)
    assert np.all(fast["error_estimate"] <= 3e-7)
    for key in ["w_hat", "area_hat", "b_eff_hat"]:
        assert np.all(np.abs(fast[key] / ref[key] - 1) <= fast["error_estimate"] + 1e-9), key
    with pytest.raises(ValueError, match="error_tol"):
        turgor.solve(cell, 0.1, error_tol=0.0)


def test_shape_arrays():
    eq = turgor.solve(turgor.Cell.symmetric(0.5, 1e-4, np.pi / 4), 0.1)
    s = eq.shape()
    n = len(s["top_x"])
    for key in ["top_s", "top_x", "top_z", "top_theta", "top_alpha", "top_moment", "bottom_x", "bottom_z"]:
        assert s[key].dtype == np.float64 and s[key].shape == (n,)
    assert s["left_lateral"].shape == (2, 2)
    # Left-right symmetric walls, and the top wall ends at the lateral walls' tops.
    np.testing.assert_allclose(s["top_x"][0], -s["top_x"][-1], rtol=0, atol=1e-14)
    np.testing.assert_allclose(s["top_x"][0], s["left_lateral"][0, 0], rtol=0, atol=1e-14)


def test_bad_input_raises_value_error_naming_the_parameter():
    with pytest.raises(ValueError, match="aspect"):
        turgor.Cell.symmetric(-1.0, 1e-4, 0.5)
    with pytest.raises(ValueError, match="theta"):
        turgor.Cell.symmetric(0.5, 1e-4, 2.0)
    with pytest.raises(ValueError, match="bending"):
        turgor.Cell.symmetric(0.5, float("nan"), 0.5)
    cell = turgor.Cell.symmetric(0.5, 1e-4, 0.5)
    with pytest.raises(ValueError, match="pressure"):
        turgor.solve(cell, -0.1)
    with pytest.raises(ValueError, match="tol"):
        turgor.solve(cell, 0.1, tol=0.0)
    # Walls are checked when they are made, not when first used.
    with pytest.raises(ValueError, match="SurfaceWall.E"):
        turgor.SurfaceWall(E=-1.0, h=1e-6, L=5e-5, theta=0.5)
    with pytest.raises(ValueError, match="non-decreasing"):
        turgor.sweep(cell, [0.1, 0.01])
    with pytest.raises(ValueError, match="order"):
        turgor.solve(cell, 0.1, order=5)


@pytest.mark.skipif(not os.path.exists(CLI), reason="the turgor binary is built by `cargo test`")
def test_both_orders_agree_within_their_estimates_and_equal_the_cli():
    cell = turgor.Cell.symmetric(0.5, 1e-4, math.pi / 4)
    four, six = (turgor.solve(cell, 0.1, order=k) for k in (4, 6))
    assert turgor.solve(cell, 0.1).as_dict() == six.as_dict()  # the default is 6th order
    for key in ["w_hat", "t_hat", "area_hat", "b_eff_hat"]:
        assert abs(getattr(four, key) / getattr(six, key) - 1) <= four.error_estimate + six.error_estimate, key
    ref = cli_json("--theta", "pi/4", "--pressure", "0.1", "--order", "4")
    assert four.as_dict()["w_hat"] == ref["w_hat"] and four.error_estimate == ref["error_estimate"]


def test_moment_sweep_marks_states_beyond_the_fold():
    # The nearly flaccid cell's thin walls buckle under small moments: at Θ = π/2 the loaded
    # branch carries μ̂ ≈ 0.0038 at 𝒫 = 1e-6, so those rows have no equilibrium; at 𝒫 = 0.1
    # it carries μ̂ = 0.01.
    cell = turgor.Cell.symmetric(0.5, 1e-4, np.pi / 2)
    d = turgor.sweep(cell, [1e-6, 0.1], moment=0.01 * 0.5)
    assert d["status"][0].startswith("no equilibrium") and "fold" in d["status"][0]
    assert d["status"][1] == "ok"
    np.testing.assert_array_equal(d["pressure"], [1e-6, 0.1])
    assert np.isnan(d["phi"][0]) and d["phi"][1] > 0.05
    assert abs(d["phi"][1] - turgor.solve(cell, 0.1, moment=0.01 * 0.5).phi) < 1e-9
    # With no row solved, the first failure is raised.
    with pytest.raises(turgor.ConvergenceError):
        turgor.sweep(cell, [1e-6], moment=0.01 * 0.5)
    # A solve says where the branch folds (μ/(Ȳ L̄), the units of `reached`), as
    # `fold_moment` (μ̂ = μ/(Ȳ L_L), here 𝒜 = 1/2) finds it: the solve's fold is located on
    # the continuation's meshes, fold_moment's on bisected ones; they differ by 1.5e-6.
    with pytest.raises(turgor.ConvergenceError) as info:
        turgor.solve(cell, 1e-6, moment=0.01 * 0.5)
    assert info.value.fold is not None and info.value.reached <= info.value.fold
    assert abs(info.value.fold - 0.5 * cell.fold_moment(1e-6)) < 1e-5 * info.value.fold


def test_non_convergence_raises_convergence_error():
    cell = turgor.Cell.symmetric(0.5, 1e-7, np.pi / 4)
    with pytest.raises(turgor.ConvergenceError) as info:
        turgor.solve(cell, 1.0, max_nodes=60)
    assert isinstance(info.value, RuntimeError)
    assert 0.0 <= info.value.pressure_reached < 1.0
    assert info.value.reached == info.value.pressure_reached
    assert info.value.target == 1.0
    assert "Try" in str(info.value)


def test_unbounded_inflation_is_a_convergence_error():
    # Hookean walls have no equilibrium beyond 𝒫 ≈ 2.15 (default cell).
    cell = turgor.Cell.symmetric(0.5, 1e-4, np.pi / 4)
    with pytest.raises(turgor.ConvergenceError) as info:
        turgor.solve(cell, 3.0)
    assert 2.0 < info.value.reached < 2.2
    assert info.value.target == 3.0
    assert "inflates without bound" in info.value.suggestion


def test_asymptotics():
    assert abs(turgor.theta_max(0.5) - 0.54093) < 1e-5
    assert turgor.flaccid_bending_modulus(np.pi / 2, 0.5, 1e-4) == 1.0
    b0 = 4 * math.pi * (math.pi**2 + 8) * 1e-4 / (math.pi**4 * 1e-4 + math.pi**2 - 8)
    assert abs(turgor.flaccid_bending_modulus(0.0, 0.5, 1e-4) / b0 - 1) < 1e-13
    assert turgor.flaccid_area(np.pi / 2, 0.5) == 1.0
    m = turgor.membrane_limit(turgor.Cell.symmetric(0.5, 1e-8, 0.7), 0.1)
    assert abs(m["phi"]) < 1e-12
    r = turgor.flaccid_response(turgor.Cell.actuator(1e6))
    assert r["kappa_eff"] < 0 < r["dkappa_dp"]


def test_gil_is_released_during_sweeps():
    cell = turgor.Cell.symmetric(0.5, 1e-7, np.pi / 4)
    pressures = np.logspace(-6, 0, 31)

    def run():
        # ~0.1 s of work (a sweep at a tight target, five times): thread start-up and the
        # machine's noise stay small against it.
        for _ in range(5):
            turgor.sweep(cell, pressures, error_tol=1e-11)

    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        run()
        one = time.perf_counter() - t0
        threads = [threading.Thread(target=run) for _ in range(2)]
        t0 = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        two = time.perf_counter() - t0
        best = min(best, two / one)
        if best < 1.6:
            break
    # Two sweeps holding the GIL would take 2× one; on 2 cores they overlap.
    assert best < 1.6, f"two concurrent sweeps took {best:.2f}× one"


def test_example_script_runs(tmp_path):
    out = subprocess.run([sys.executable, str(ROOT / "examples" / "fig3.py"), str(tmp_path / "fig3.png")],
                         check=True, capture_output=True, text=True)
    assert "Fig. 3 sweep" in out.stdout


def test_walls_and_cells_are_validated_at_construction():
    with pytest.raises(ValueError, match="theta"):
        turgor.SurfaceWall(E=1e8, h=1e-6, L=5e-5, theta=2.0)
    with pytest.raises(ValueError, match="SurfaceWall.h"):
        turgor.SurfaceWall(E=1e8, h=float("nan"), L=5e-5, theta=0.5)
    with pytest.raises(ValueError, match="SurfaceWall.h"):
        turgor.SurfaceWall(E=1e8, h=1e-3, L=5e-5, theta=0.5)  # ℬ > 1: thicker than long
    with pytest.raises(ValueError, match="LateralWall.L"):
        turgor.LateralWall(E=1e8, h=1e-6, L=0.0)
    wall = turgor.SurfaceWall(E=1e8, h=1e-6, L=5e-5, theta=0.5)
    with pytest.raises(ValueError, match="lateral.L"):  # 𝒜 = 1e-8: outside the usable ratios
        turgor.Cell(top=wall, bottom=wall, lateral=turgor.LateralWall(E=1e8, h=1e-6, L=5e-13))
    with pytest.raises(ValueError, match="bending"):
        turgor.Cell.symmetric(0.5, 1e-300, 0.5)


def test_helpers_validate_their_input():
    for call, name in [
        (lambda: turgor.theta_max(float("nan")), "aspect"),
        (lambda: turgor.theta_max(-1.0), "aspect"),
        (lambda: turgor.flaccid_area(0.5, 0.0), "aspect"),
        (lambda: turgor.flaccid_width(3.0), "theta"),
        (lambda: turgor.flaccid_bending_modulus(0.3, 0.5, 0.0), "bending"),
        (lambda: turgor.turgid_bending_modulus(0, 0, 0, 0), "w0"),
        (lambda: turgor.turgid_bending_modulus_hat(1.0, 1.0, 0.5, float("inf")), "pressure_hat"),
    ]:
        with pytest.raises(ValueError, match=name):
            call()
    assert math.isfinite(turgor.flaccid_area(0.5, 0.5))


def test_an_empty_sweep_has_every_column_empty():
    cell = turgor.Cell.symmetric(0.5, 1e-4, 0.5)
    full = turgor.sweep(cell, [0.1])
    empty = turgor.sweep(cell, [])
    assert set(empty) == set(full)
    for key, value in empty.items():
        assert len(value) == 0, key
        if key != "status":
            assert isinstance(value, np.ndarray) and value.dtype == np.float64, key
    # With a moment the moduli are not defined: the same columns as a non-empty sweep.
    assert set(turgor.sweep(cell, [], 1e-4)) == set(turgor.sweep(cell, [0.1], 1e-4))


def test_cells_and_equilibria_pickle_and_copy():
    wall = turgor.SurfaceWall(E=5e8, h=1e-6, L=5e-5, theta=0.7)
    cell = turgor.Cell(top=wall, bottom=turgor.SurfaceWall(E=4e8, h=1e-6, L=5e-5, theta=0.5),
                       lateral=turgor.LateralWall(E=5e8, h=1e-6, L=2.5e-5))
    for c in [cell, turgor.Cell.symmetric(0.5, 1e-4, 0.7)]:
        for other in [pickle.loads(pickle.dumps(c)), copy.copy(c), copy.deepcopy(c)]:
            assert other == c and repr(other) == repr(c)
    assert pickle.loads(pickle.dumps(wall)) == wall
    eq = turgor.solve(cell, 1e5, error_tol=3e-7)
    for other in [pickle.loads(pickle.dumps(eq)), copy.copy(eq), copy.deepcopy(eq)]:
        assert other.as_dict() == eq.as_dict()
        assert other.cell == eq.cell and other.tension == eq.tension
    # The unpickled result's wall profiles come from the same solve: bit for bit equal.
    again = pickle.loads(pickle.dumps(eq))
    a, b = eq.shape(), again.shape()
    assert set(a) == set(b)
    for key in a:
        assert np.array_equal(a[key], b[key]), key


def test_ctrl_c_interrupts_a_long_sweep_promptly():
    # A sweep of many stiff states (tens of seconds); SIGINT after it started must raise
    # KeyboardInterrupt within a fraction of a second (the signal is checked between states).
    # Python keeps SIGINT ignored when it starts with it ignored (a background job of a
    # non-interactive shell, as some CI runners start the tests): restore Python's handler.
    script = (
        "import signal, time, numpy as np, turgor\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "cell = turgor.Cell.symmetric(0.5, 1e-7, 0.7)\n"
        "print('start', flush=True)\n"
        "t0 = time.perf_counter()\n"
        "try:\n"
        "    turgor.sweep(cell, np.logspace(-6, 0, 20000), error_tol=1e-11)\n"
        "    print('finished', flush=True)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "start"
    time.sleep(0.5)
    sent = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=30)
    waited = time.perf_counter() - sent
    assert out.strip() == "interrupted", out
    assert waited < 5.0, f"{waited:.1f} s after SIGINT"
